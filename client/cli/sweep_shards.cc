#include "sweep_shards.h"

#include <algorithm>
#include <map>
#include <string>
#include <utility>

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

bool IsTwoDimensional(const v1::SweepRequest& request) {
  return !request.outer().parameter().empty();
}

std::size_t OuterCount(const v1::SweepRequest& request) {
  return IsTwoDimensional(request) ? static_cast<std::size_t>(request.outer().values_size()) : 1;
}

std::vector<std::size_t> Iota(std::size_t begin, std::size_t end) {
  std::vector<std::size_t> indices;
  for (std::size_t i = begin; i < end; ++i) indices.push_back(i);
  return indices;
}

SweepShard MakeShard(const v1::SweepRequest& request, std::vector<std::size_t> inner,
                     std::vector<std::size_t> outer) {
  SweepShard shard;
  shard.request = request;
  shard.request.mutable_inner()->clear_values();
  for (std::size_t i : inner) {
    shard.request.mutable_inner()->add_values(request.inner().values(static_cast<int>(i)));
  }
  if (IsTwoDimensional(request)) {
    shard.request.mutable_outer()->clear_values();
    for (std::size_t o : outer) {
      shard.request.mutable_outer()->add_values(request.outer().values(static_cast<int>(o)));
    }
  }
  shard.inner = std::move(inner);
  shard.outer = std::move(outer);
  return shard;
}

// "inner.values[L]" -> "inner.values[G]" for every local index L of `prefix`'s axis.
std::string RenameAxisPositions(std::string text, const std::string& prefix,
                                const std::vector<std::size_t>& original) {
  const std::string opening = prefix + ".values[";
  for (std::size_t at = text.find(opening); at != std::string::npos;
       at = text.find(opening, at + 1)) {
    const std::size_t digits = at + opening.size();
    const std::size_t close = text.find(']', digits);
    if (close == std::string::npos) break;
    std::size_t local = 0;
    try {
      local = std::stoul(text.substr(digits, close - digits));
    } catch (const std::exception&) {
      continue;
    }
    if (local >= original.size()) continue;
    text.replace(digits, close - digits, std::to_string(original[local]));
  }
  return text;
}

}  // namespace

std::vector<SweepShard> SplitSweep(const v1::SweepRequest& request, int shards) {
  const std::size_t inner_count = static_cast<std::size_t>(request.inner().values_size());
  const std::size_t outer_count = OuterCount(request);
  const bool continuation = request.continuation() != v1::CONTINUATION_NONE;
  const bool split_outer =
      IsTwoDimensional(request) && (continuation || outer_count >= inner_count);
  const std::size_t count = split_outer ? outer_count : inner_count;
  std::size_t pieces = static_cast<std::size_t>(std::max(shards, 1));
  if (continuation && !split_outer) pieces = 1;  // one line: cannot be split
  pieces = std::clamp<std::size_t>(pieces, 1, std::max<std::size_t>(count, 1));

  std::vector<SweepShard> result;
  for (std::size_t k = 0; k < pieces; ++k) {
    // Contiguous blocks whose sizes differ by one at most.
    const std::size_t begin = k * count / pieces;
    const std::size_t end = (k + 1) * count / pieces;
    result.push_back(split_outer ? MakeShard(request, Iota(0, inner_count), Iota(begin, end))
                                 : MakeShard(request, Iota(begin, end), Iota(0, outer_count)));
  }
  return result;
}

std::vector<SweepShard> RemainingShards(const v1::SweepRequest& request, const SweepShard& shard,
                                        const std::unordered_set<std::uint64_t>& delivered) {
  const std::uint64_t inner_count = static_cast<std::uint64_t>(request.inner().values_size());
  const bool continuation = request.continuation() != v1::CONTINUATION_NONE;
  // Missing inner indices -> the outer indices missing exactly those (in order).
  std::map<std::vector<std::size_t>, std::vector<std::size_t>> groups;
  for (std::size_t o : shard.outer) {
    std::vector<std::size_t> missing;
    for (std::size_t i : shard.inner) {
      if (!delivered.contains(o * inner_count + i)) missing.push_back(i);
    }
    if (missing.empty()) continue;
    groups[continuation ? shard.inner : missing].push_back(o);
  }
  std::vector<SweepShard> result;
  for (auto& [inner, outer] : groups) result.push_back(MakeShard(request, inner, outer));
  return result;
}

std::optional<SweepShard> WithValidPoint(const v1::SweepRequest& request, const SweepShard& shard,
                                         std::size_t inner, std::size_t outer) {
  const bool whole_lines =
      shard.inner.size() == static_cast<std::size_t>(request.inner().values_size());
  const bool continuation = request.continuation() != v1::CONTINUATION_NONE;
  if (whole_lines && IsTwoDimensional(request)) {
    std::vector<std::size_t> outers = shard.outer;
    outers.push_back(outer);
    return MakeShard(request, shard.inner, std::move(outers));
  }
  if (continuation) return std::nullopt;  // the point would join, and change, a line
  std::vector<std::size_t> inners = shard.inner;
  inners.push_back(inner);
  return MakeShard(request, std::move(inners), shard.outer);
}

void ToOriginalPoint(const v1::SweepRequest& request, const SweepShard& shard,
                     v1::SweepPoint* point) {
  const std::uint64_t inner_count = static_cast<std::uint64_t>(request.inner().values_size());
  const std::size_t inner = shard.inner.at(point->inner_index());
  const std::size_t outer = shard.outer.at(point->outer_index());
  point->set_inner_index(inner);
  point->set_outer_index(outer);
  point->set_index(outer * inner_count + inner);
  point->set_total(inner_count * OuterCount(request));
  if (!point->error().empty()) {
    std::string error = RenameAxisPositions(point->error(), "inner", shard.inner);
    if (IsTwoDimensional(request)) error = RenameAxisPositions(error, "outer", shard.outer);
    point->set_error(error);
  }
}

}  // namespace gearrattle::cli
