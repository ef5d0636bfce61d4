// Replay driver for the fuzz targets in builds without libFuzzer (the release and gcc ASan/UBSan
// suites): runs LLVMFuzzerTestOneInput on every corpus file, then on a fixed number of
// deterministic pseudo-random mutations of each (bit flips, byte and token insertions, erasures,
// duplications, splices with another corpus file). Same seed, same inputs: a failure reproduces.
//   <target>_fuzz [--mutations N] [--seed S] [--max-len BYTES] [--keep-input FILE] PATH...
// PATH: a corpus file or a folder of them. A crash or sanitizer report ends the run (the test
// fails); with --keep-input, FILE then holds the input that failed (each input is written there
// before it runs; the file is removed when the run ends cleanly).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

/// splitmix64: small, fast, and the same sequence on every platform.
struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
};

// Tokens that change the structure of text formats (JSON, YAML, number fields) more than a random
// byte does.
const char* const kTokens[] = {
    "{",    "}",     "[",  "]",  "\"",        ":",       ",",          "null",
    "true", "false", "-1", "0",  "1e308",     "-0",      "nan",        "inf",
    "NaN",  "\n",    "- ", ": ", "\\u0000",   "\\ud800", "4294967296", "-9223372036854775809",
    "#",    "\t",    "&a", "*a", "!!binary ", "~",       "1e-320",     "18446744073709551615"};

/// b[at, at + erase) replaced by src[0, n), through a fresh buffer (gcc 12 -O3 reports false
/// -Wstringop-overflow for vector::insert of a range).
void replaceRange(Bytes& b, std::size_t at, std::size_t erase, const std::uint8_t* src,
                  std::size_t n) {
  Bytes out(b.size() - erase + n);
  if (at > 0) std::memcpy(out.data(), b.data(), at);
  if (n > 0) std::memcpy(out.data() + at, src, n);
  const std::size_t tail = b.size() - at - erase;
  if (tail > 0) std::memcpy(out.data() + at + n, b.data() + at + erase, tail);
  b.swap(out);
}

void mutateOnce(Bytes& b, const std::vector<Bytes>& corpus, Rng& rng, std::size_t max_len) {
  switch (rng.below(9)) {
    case 0:  // flip a bit
      if (!b.empty()) b[rng.below(b.size())] ^= static_cast<std::uint8_t>(1u << rng.below(8));
      break;
    case 1:  // a random byte
      if (!b.empty()) b[rng.below(b.size())] = static_cast<std::uint8_t>(rng.next());
      break;
    case 2: {  // an extreme 1, 2 or 4 byte value (lengths, counts, enum values)
      if (b.empty()) break;
      static const std::uint32_t values[] = {
          0u, 1u, 0x7Fu, 0x80u, 0xFFu, 0x7FFFu, 0xFFFFu, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFFu};
      const std::uint32_t v = values[rng.below(std::size(values))];
      const std::size_t width = std::size_t{1} << rng.below(3);
      const std::size_t at = rng.below(b.size());
      for (std::size_t k = 0; k < width && at + k < b.size(); ++k) {
        b[at + k] = static_cast<std::uint8_t>(v >> (8 * k));
      }
      break;
    }
    case 3: {  // erase a range
      if (b.empty()) break;
      const std::size_t at = rng.below(b.size());
      const std::size_t n = 1 + rng.below(std::min<std::size_t>(b.size() - at, 16));
      replaceRange(b, at, n, nullptr, 0);
      break;
    }
    case 4: {  // insert random bytes
      const std::size_t at = rng.below(b.size() + 1);
      const std::size_t n = 1 + rng.below(8);
      std::uint8_t ins[8];
      for (auto& c : ins) c = static_cast<std::uint8_t>(rng.next());
      replaceRange(b, at, 0, ins, n);
      break;
    }
    case 5: {  // insert a token
      const std::string_view t = kTokens[rng.below(std::size(kTokens))];
      const std::size_t at = rng.below(b.size() + 1);
      replaceRange(b, at, 0, reinterpret_cast<const std::uint8_t*>(t.data()), t.size());
      break;
    }
    case 6: {  // duplicate a range
      if (b.empty()) break;
      const std::size_t at = rng.below(b.size());
      const std::size_t n = 1 + rng.below(std::min<std::size_t>(b.size() - at, 64));
      const Bytes copy(b.data() + at, b.data() + at + n);
      replaceRange(b, rng.below(b.size() + 1), 0, copy.data(), copy.size());
      break;
    }
    case 7: {  // splice: this file's head, another file's tail
      const Bytes& other = corpus[rng.below(corpus.size())];
      const std::size_t head = rng.below(b.size() + 1);
      const std::size_t tail = rng.below(other.size() + 1);
      replaceRange(b, head, b.size() - head, other.data() + tail, other.size() - tail);
      break;
    }
    default:  // truncate
      b.resize(rng.below(b.size() + 1));
      break;
  }
  if (b.size() > max_len) b.resize(max_len);
}

bool readFile(const fs::path& p, Bytes& out) {
  std::FILE* f = std::fopen(p.c_str(), "rb");
  if (f == nullptr) return false;
  out.clear();
  std::uint8_t chunk[4096];
  std::size_t n = 0;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) out.insert(out.end(), chunk, chunk + n);
  const bool ok = std::ferror(f) == 0;
  std::fclose(f);
  return ok;
}

std::string g_pending_path;  // where the input about to run is kept (see run())

void run(const Bytes& input) {
  // Written before the call so that an input that kills the process (sanitizer abort, crash) is
  // on disk afterwards; removed by main() at a clean exit.
  if (!g_pending_path.empty()) {
    if (std::FILE* f = std::fopen(g_pending_path.c_str(), "wb"); f != nullptr) {
      if (!input.empty()) (void)std::fwrite(input.data(), 1, input.size(), f);
      std::fclose(f);
    }
  }
  // A copy of exactly `size` bytes: ASan then sees a read past the end.
  std::unique_ptr<std::uint8_t[]> exact(new std::uint8_t[input.size() == 0 ? 1 : input.size()]);
  if (!input.empty()) std::memcpy(exact.get(), input.data(), input.size());
  (void)LLVMFuzzerTestOneInput(exact.get(), input.size());
}

}  // namespace

int main(int argc, char** argv) {
  long mutations = 200;
  std::uint64_t seed = 1;
  std::size_t max_len = 1 << 20;
  std::vector<fs::path> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--mutations") {
      mutations = std::strtol(value(), nullptr, 10);
    } else if (a == "--seed") {
      seed = std::strtoull(value(), nullptr, 10);
    } else if (a == "--max-len") {
      max_len = std::strtoull(value(), nullptr, 10);
    } else if (a == "--keep-input") {
      g_pending_path = value();
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    } else {
      paths.emplace_back(a);
    }
  }
  std::vector<fs::path> files;
  for (const fs::path& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      for (const auto& e : fs::directory_iterator(p, ec)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    } else if (fs::is_regular_file(p, ec)) {
      files.push_back(p);
    } else {
      std::fprintf(stderr, "no such corpus file or folder: %s\n", p.c_str());
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<Bytes> corpus(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (!readFile(files[i], corpus[i])) {
      std::fprintf(stderr, "cannot read %s\n", files[i].c_str());
      return 2;
    }
  }
  if (corpus.empty()) {
    std::fprintf(stderr, "no corpus files: nothing was fuzzed\n");
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t executions = 0;
  for (const Bytes& b : corpus) {
    run(b);
    ++executions;
  }
  Rng rng{seed};
  for (std::size_t f = 0; f < corpus.size(); ++f) {
    for (long m = 0; m < mutations; ++m) {
      Bytes b = corpus[f];
      const std::size_t steps = 1 + rng.below(4);
      for (std::size_t s = 0; s < steps; ++s) mutateOnce(b, corpus, rng, max_len);
      run(b);
      ++executions;
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!g_pending_path.empty()) std::remove(g_pending_path.c_str());
  std::printf("%zu corpus files, %llu executions (%ld mutations each), %.2f s, no crash\n",
              corpus.size(), static_cast<unsigned long long>(executions), mutations, secs);
  return 0;
}
