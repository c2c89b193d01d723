# Test settings over docker/compose.yaml, for tests/container/test_compose_stack.py:
#   podman-compose -f docker/compose.yaml -f tests/container/compose.test.yaml up -d
# The same two as the host scale-out test (tests/scaleout/test_scaleout.py) gives its
# replicas, for the same reasons.
services:
  server:
    environment:
      # No memory LRU in front of Redis: every hit a replica reports came from Redis.
      GEARRATTLE_CACHE_ENTRIES: "0"
      # One solver thread per replica: a 200-point shard then lasts long enough for a
      # replica to be killed in the middle of it.
      GEARRATTLE_WORKERS: "1"
