// The driver of the fuzz targets in the default (gcc) build, where libFuzzer is not
// available: runs LLVMFuzzerTestOneInput on every file of the committed corpus, then on
// a bounded number of seeded mutations of them (byte flips, inserts, deletes, repeats,
// splices of two entries), so that `make test` exercises every target for seconds.
// A crash, a sanitizer report or an escaped exception fails the test. The open-ended,
// coverage-guided run is `make fuzz` (libFuzzer, clang; docs/testing.md).
//   NAME_fuzz EXECUTIONS SEED CORPUS_DIR_OR_FILE...
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

void run(const std::string& input) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

// One random edit of `s`, with `other` (another corpus entry) as splice material.
void mutate(std::string& s, const std::string& other, std::mt19937_64& rng) {
  static const char* tokens[] = {
      "\n", " ",  "#",  "<",   ">",     ":",      ",",   "-",   "[",  "]",  "{",
      "}",  "&a", "*a", "0",   "1e308", "-1e308", "nan", "inf", "0x", "FF", "999999999999",
      "\"", "'",  "\t", "\r\n"};
  const std::size_t at = s.empty() ? 0 : rng() % (s.size() + 1);
  switch (rng() % 6) {
    case 0:
      if (at < s.size()) s[at] = static_cast<char>(s[at] ^ (1u << (rng() % 8)));
      break;
    case 1:
      s.insert(at, tokens[rng() % std::size(tokens)]);
      break;
    case 2:
      if (at < s.size()) s.erase(at, 1 + rng() % 8);
      break;
    case 3:
      if (at < s.size()) s.insert(at, s.substr(at, 1 + rng() % 32));
      break;
    case 4:
      if (!other.empty()) s.insert(at, other.substr(rng() % other.size(), 1 + rng() % 64));
      break;
    default:
      s.insert(at, 1, static_cast<char>(rng() % 256));
      break;
  }
}

void read_into(std::vector<std::string>& corpus, const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  corpus.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s EXECUTIONS SEED CORPUS_DIR_OR_FILE...\n", argv[0]);
    return 2;
  }
  std::vector<std::string> corpus;
  for (int a = 3; a < argc; ++a) {
    const std::filesystem::path p(argv[a]);
    if (!std::filesystem::is_directory(p)) {
      read_into(corpus, p);
      continue;
    }
    std::vector<std::filesystem::path> files;  // sorted: the same mutations on every machine
    for (const auto& entry : std::filesystem::directory_iterator(p))
      if (entry.is_regular_file()) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) read_into(corpus, f);
  }
  if (corpus.empty()) {
    std::fprintf(stderr, "%s: no corpus files\n", argv[0]);
    return 2;
  }
  for (const std::string& input : corpus) run(input);
  const long executions = std::atol(argv[1]);
  std::mt19937_64 rng(std::strtoull(argv[2], nullptr, 10));
  for (long i = 0; i < executions; ++i) {
    std::string input = corpus[rng() % corpus.size()];
    const std::string& other = corpus[rng() % corpus.size()];
    for (int edits = 1 + static_cast<int>(rng() % 4); edits > 0; --edits) mutate(input, other, rng);
    run(input);
  }
  std::printf("%zu corpus inputs and %ld mutations: no crash\n", corpus.size(), executions);
  return 0;
}
