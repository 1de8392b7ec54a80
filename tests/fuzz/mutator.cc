#include "tests/fuzz/mutator.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <utility>

namespace tapsim::fuzz {

std::vector<std::string> ReadCorpus(const std::string& dir) {
  std::vector<std::filesystem::path> paths;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.is_regular_file()) paths.push_back(entry.path());
  }
  std::sort(paths.begin(), paths.end());
  std::vector<std::string> corpus;
  for (const auto& p : paths) {
    std::ifstream in(p, std::ios::binary);
    corpus.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return corpus;
}

Mutator::Mutator(std::vector<std::string> corpus, uint64_t seed)
    : corpus_(std::move(corpus)), state_(seed) {}

// splitmix64: small, fast and the same everywhere.
uint64_t Mutator::NextWord() {
  uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

uint64_t Mutator::Uniform(uint64_t n) { return NextWord() % n; }

std::string Mutator::Next() {
  std::string s = corpus_[Uniform(corpus_.size())];
  if (Uniform(16) == 0) return s;
  const int edits = 1 + static_cast<int>(Uniform(4));
  for (int k = 0; k < edits; ++k) Edit(s);
  return s;
}

void Mutator::SwapNumber(std::string& s) {
  static const char* const kNumbers[] = {
      "0",    "-0",   "-1",    "1e308", "-1e308", "1e-320", "nan", "inf",  "-inf",
      "1e999", "2147483647", "2147483648", "-2147483649", "4294967296",
      "9223372036854775807", "18446744073709551616", "0.5", "1e6", "1e7", "1e8", "3"};
  // A run of digit-like characters at a random place, replaced whole.
  size_t at = Uniform(s.size() + 1);
  while (at < s.size() && !(std::isdigit(static_cast<unsigned char>(s[at])))) ++at;
  size_t end = at;
  while (end < s.size() && (std::isdigit(static_cast<unsigned char>(s[end])) || s[end] == '.' ||
                            s[end] == 'e' || s[end] == '-' || s[end] == '+'))
    ++end;
  s.replace(at, end - at, kNumbers[Uniform(std::size(kNumbers))]);
}

void Mutator::Edit(std::string& s) {
  static const char kBytes[] = {'\0', '\xff', '\x7f', '\x80', '\xc3', '0', '9', '-', '.', 'e',
                                '"',  ',',    ':',    '\n',   ' ',    '{', '}', '[', ']', '#'};
  const size_t n = s.size();
  switch (Uniform(9)) {
    case 0:  // flip a bit
      if (n > 0) s[Uniform(n)] ^= static_cast<char>(1u << Uniform(8));
      break;
    case 1:  // a boundary byte
      if (n > 0) s[Uniform(n)] = kBytes[Uniform(sizeof kBytes)];
      break;
    case 2: {  // cut a range
      if (n == 0) break;
      const size_t at = Uniform(n);
      s.erase(at, 1 + Uniform(std::min<size_t>(16, n - at)));
      break;
    }
    case 3: {  // repeat a range
      if (n == 0) break;
      const size_t at = Uniform(n);
      const size_t len = 1 + Uniform(std::min<size_t>(32, n - at));
      s.insert(Uniform(n + 1), s.substr(at, len));
      break;
    }
    case 4: {  // random bytes
      std::string bytes(1 + Uniform(8), '\0');
      for (char& c : bytes) c = static_cast<char>(Uniform(256));
      s.insert(Uniform(n + 1), bytes);
      break;
    }
    case 5:
      SwapNumber(s);
      break;
    case 6: {  // splice: our head, another entry's tail
      const std::string& other = corpus_[Uniform(corpus_.size())];
      s = s.substr(0, Uniform(n + 1)) + other.substr(Uniform(other.size() + 1));
      break;
    }
    case 7:  // truncate
      s.resize(Uniform(n + 1));
      break;
    default: {  // overwrite 8 bytes with a random word (counts and lengths in binary input)
      if (n < 8) break;
      const size_t at = Uniform(n - 7);
      uint64_t w = NextWord();
      if (Uniform(2) == 0) w &= 0xff;  // small values are more interesting than huge ones
      for (int k = 0; k < 8; ++k) s[at + k] = static_cast<char>(w >> (8 * k));
      break;
    }
  }
}

Budget::Budget(int default_iterations, double default_seconds) {
  iterations = default_iterations;
  double seconds = default_seconds;
  if (const char* v = std::getenv("TAPSIM_FUZZ_ITERATIONS")) iterations = std::atoi(v);
  if (const char* v = std::getenv("TAPSIM_FUZZ_SECONDS")) seconds = std::atof(v);
  deadline = std::chrono::steady_clock::now() +
             std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                 std::chrono::duration<double>(seconds));
}

bool Budget::Expired() const { return std::chrono::steady_clock::now() > deadline; }

}  // namespace tapsim::fuzz
