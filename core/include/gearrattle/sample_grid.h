// The fixed-step sample grid of a simulation: t_k = k * dt for k = 0 .. size() - 1, both
// ends of [0, t_end] included.
#pragma once

#include <cstdint>

namespace gearrattle::core {

// t_end belongs to the grid when it is a whole number of steps up to the rounding of the
// inputs. Decimal inputs are rarely exact in binary (3000 * 1e-5 evaluates to
// 0.030000000000000002 > 0.03), so a grid time within kEndSlackUlps of t_end, above or
// below it, is the last one and is reported as t_end itself. The rounding of t_end, dt and
// k * dt adds up to 1.5 ulps; 4 leaves margin and stays far below one step for any grid
// of fewer than 10^14 steps.
class SampleGrid {
 public:
  static constexpr double kEndSlackUlps = 4.0;
  // size() of a grid whose count would not be exact in doubles (t_end / dt >= 1e15): more
  // than any service limit, so callers refuse it before asking for times.
  static constexpr std::uint64_t kSaturated = std::uint64_t{1} << 62;

  // dt <= 0 (or not finite) gives the empty grid.
  SampleGrid(double t_end_s, double dt_s);

  std::uint64_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  // min(k dt, t_end), with the last time exactly t_end when it is on the grid; k < size().
  double Time(std::uint64_t k) const;
  // Whether t is exactly one of the grid times.
  bool Contains(double t) const;

 private:
  double t_end_s_;
  double dt_s_;
  std::uint64_t size_ = 0;
  bool end_on_grid_ = false;
};

}  // namespace gearrattle::core
