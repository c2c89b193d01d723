// A one-line progress bar on stderr for long sweeps, drawn only when stderr is a terminal
// so that logs and pipes never receive carriage returns.
#pragma once

#include <cstdint>

namespace gearrattle::cli {

class ProgressBar {
 public:
  ProgressBar();  // enabled when isatty(stderr)
  ~ProgressBar() { Finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void Update(std::uint64_t completed, std::uint64_t total);
  // Erases the bar (idempotent).
  void Finish();

 private:
  bool enabled_;
  bool drawn_ = false;
};

}  // namespace gearrattle::cli
