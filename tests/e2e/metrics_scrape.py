"""Scraping a gearrattle-server's /metrics (Prometheus text format) in tests."""

import re
import urllib.request

# The line the server prints at start when --metrics-listen is given.
METRICS_LINE = re.compile(r"metrics at (http://\S+/metrics)")
_SAMPLE = re.compile(r"^([a-zA-Z_:][a-zA-Z0-9_:]*)(?:\{(.*)\})?\s+(\S+)$")
_LABEL = re.compile(r'([a-zA-Z_][a-zA-Z0-9_]*)="((?:[^"\\]|\\.)*)"')


def scrape(url):
    """{(name, frozenset of (label, value)): float} of one scrape, its Content-Type and
    its text. Fails on a line that is not a sample of the text format, or a series listed
    twice."""
    with urllib.request.urlopen(url, timeout=10) as response:
        content_type = response.headers.get("Content-Type")
        text = response.read().decode("utf-8")
    return parse(text), content_type, text


def parse(text):
    """The samples of a scrape's text, as scrape() returns them (the container tests
    fetch the text from inside a container)."""
    samples = {}
    for line in text.splitlines():
        if not line or line.startswith("#"):
            continue
        match = _SAMPLE.match(line)
        assert match, f"not a sample line of the text format: {line!r}"
        name, labels, number = match.groups()
        key = (name, frozenset(_LABEL.findall(labels or "")))
        assert key not in samples, f"series listed twice: {line!r}"
        samples[key] = float(number)
    return samples


def value(samples, name, **labels):
    return samples.get((name, frozenset(labels.items())), 0.0)
