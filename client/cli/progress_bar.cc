#include "progress_bar.h"

#include <unistd.h>

#include <cstdio>
#include <string>

namespace gearrattle::cli {

ProgressBar::ProgressBar() : enabled_(isatty(STDERR_FILENO) == 1) {}

void ProgressBar::Update(std::uint64_t completed, std::uint64_t total) {
  if (!enabled_ || total == 0) return;
  constexpr int kWidth = 40;
  const double fraction = static_cast<double>(completed) / static_cast<double>(total);
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "\r[%s] %llu/%llu points (%3.0f%%)", bar.c_str(),
               static_cast<unsigned long long>(completed), static_cast<unsigned long long>(total),
               100.0 * fraction);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::Finish() {
  if (!drawn_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  drawn_ = false;
}

}  // namespace gearrattle::cli
