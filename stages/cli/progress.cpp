#include "progress.hpp"

#include <unistd.h>

namespace divnav::cli {

Progress::Progress(std::string what, double line_every_s, std::FILE* out)
    : what_(std::move(what)),
      line_every_s_(line_every_s),
      out_(out),
      tty_(::isatty(::fileno(out)) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void Progress::update(int done, int total, int errors) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  // A terminal redraws at most once a second (and at each new item); a log gets a line every
  // line_every_s seconds.
  const bool due = tty_ ? (since >= 1.0 || done != last_done_) : since >= line_every_s_;
  if (due) draw(done, total, errors, false);
}

void Progress::finish(int done, int total, int errors) { draw(done, total, errors, true); }

void Progress::draw(int done, int total, int errors, bool last) {
  const auto now = std::chrono::steady_clock::now();
  last_draw_ = now;
  last_done_ = done;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = done > 0 ? elapsed / done * (total - done) : 0.0;
  if (tty_) {
    constexpr int kWidth = 40;
    const int filled = total > 0 ? done * kWidth / total : kWidth;
    std::fprintf(out_, "\r[%s%s] %d/%d %s, %d errors, %.0f s elapsed, ETA %.0f s %s",
                 std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), done, total,
                 what_.c_str(), errors, elapsed, eta, last ? "\n" : "");
  } else {
    std::fprintf(out_, "progress: %d/%d %s, %d errors, %.0f s elapsed, ETA %.0f s\n", done, total,
                 what_.c_str(), errors, elapsed, eta);
  }
  std::fflush(out_);
}

}  // namespace divnav::cli
