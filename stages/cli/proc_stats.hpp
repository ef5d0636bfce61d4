#pragma once
// Facts about processes from /proc for the `divnav` harnesses (bench latency, faults): CPU time,
// resident memory, this program's path.
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "text_file.hpp"

namespace divnav::cli {

/// CPU seconds (user + system), peak and current resident set (MiB) of a process (0: this one);
/// zeros if it is gone.
struct ProcSample {
  double cpu_s = 0.0;
  double peak_rss_mib = 0.0;
  double rss_mib = 0.0;
};

inline ProcSample procSample(pid_t pid) {
  const std::string base = pid == 0 ? std::string("/proc/self") : "/proc/" + std::to_string(pid);
  ProcSample u;
  const std::string text = readTextFile(base + "/stat");
  const auto close = text.rfind(')');
  if (close != std::string::npos && close + 2 < text.size()) {
    std::istringstream in(text.substr(close + 2));
    std::vector<std::string> f;
    for (std::string field; in >> field;) f.push_back(field);
    // After the command: state is field 3, utime 14 and stime 15 (1-based, man proc).
    if (f.size() > 13) {
      const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
      u.cpu_s = (std::stod(f[11]) + std::stod(f[12])) / tick;
    }
  }
  std::ifstream status(base + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) u.peak_rss_mib = std::stod(line.substr(6)) / 1024.0;
    if (line.rfind("VmRSS:", 0) == 0) u.rss_mib = std::stod(line.substr(6)) / 1024.0;
  }
  return u;
}

/// CPU seconds of the calling thread.
inline double threadCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// The running `divnav` binary ("divnav" if /proc/self/exe cannot be read).

}  // namespace divnav::cli
