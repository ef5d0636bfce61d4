#pragma once
// Progress of a long command, in the form that suits where it goes: on a terminal a bar redrawn
// in place (at most once a second); into a log file or a pipe one line every `line_every_s`
// seconds and a last line at the end (never carriage returns piling up into one huge line).
#include <chrono>
#include <cstdio>
#include <string>

namespace divnav::cli {

class Progress {
 public:
  /// `out` is the stream written to (stderr by default); `what` names the unit ("episodes").
  explicit Progress(std::string what, double line_every_s = 10.0, std::FILE* out = stderr);
  /// Reports `done` of `total` (and `errors`); draws if it is time to.
  void update(int done, int total, int errors);
  /// The final state, always drawn (ends the bar's line on a terminal).
  void finish(int done, int total, int errors);

 private:
  void draw(int done, int total, int errors, bool last);

  std::string what_;
  double line_every_s_;
  std::FILE* out_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  int last_done_ = -1;
};

}  // namespace divnav::cli
