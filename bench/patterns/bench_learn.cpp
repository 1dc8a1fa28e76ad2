// Learning one region from many samples: time and peak memory of each stage.
//   bench_learn [SIZES...]          default: 20000 50000 (8 FAPs); each size in its own process
//   bench_learn --write N FILE      writes the N-sample data set as CSV (for scipy_compare.sh)
//   bench_learn --linkage N FILE    writes our merge list for it (SciPy layout, CSV)
//   bench_learn --one-thread SIZES  the linkage on one thread (distances still use two)
// Targets (issue 3): 20,000 samples in < 10 s, 50,000 in < 60 s on the 2-core machine.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include "patterns/learn.h"
#include "patterns/report.h"

namespace {

using fapx::SampleMatrix;

// Samples like a region's: 12 motion directions over 8 FAPs, each sample one direction
// times a random amplitude, plus tracking noise. Deterministic, and continuous (no equal
// distances), so the dendrogram is unique and comparable with SciPy's merge by merge.
SampleMatrix make_samples(long n) {
  constexpr int kFaps = 8;
  constexpr int kPatterns = 12;
  std::mt19937_64 rng(20261213);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> amplitude(-300.0, 300.0);
  double directions[kPatterns][kFaps];
  for (auto& d : directions) {
    for (double& v : d) v = gauss(rng);
  }
  std::uniform_int_distribution<int> pick(0, kPatterns - 1);
  SampleMatrix x(n, kFaps);
  for (long i = 0; i < n; ++i) {
    const int p = pick(rng);
    const double a = amplitude(rng);
    for (int k = 0; k < kFaps; ++k) x(i, k) = a * directions[p][k] + 3.0 * gauss(rng);
  }
  return x;
}

// Megabytes of this process's memory in transparent huge pages now (AnonHugePages of
// /proc/self/smaps_rollup; -1 where it cannot be read). The kernel grants them or not
// depending on the memory's fragmentation, and the strided reads of the linkage are much
// slower without them, so each figure says which case it is.
double huge_page_megabytes() {
  std::ifstream smaps("/proc/self/smaps_rollup");
  std::string key;
  double kilobytes = 0;
  while (smaps >> key) {
    if (key == "AnonHugePages:" && smaps >> kilobytes) return kilobytes / 1024.0;
  }
  return -1;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// --one-thread: the linkage on one thread throughout (to see what the second one gives).
std::size_t g_two_threads_from = fapx::kUpgmaTwoThreadsFrom;

void run(long n) {
  const SampleMatrix x = make_samples(n);
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = cpu_seconds();

  auto t = std::chrono::steady_clock::now();
  double c = cpu_seconds();
  fapx::CondensedDistances d = fapx::condensed_distances(x);
  const double t_distances = seconds_since(t);
  const double huge_pages = huge_page_megabytes();
  const double c_distances = cpu_seconds() - c;
  c = cpu_seconds();

  t = std::chrono::steady_clock::now();
  const std::vector<fapx::Merge> merges =
      fapx::upgma_linkage(std::move(d), static_cast<size_t>(n), nullptr, g_two_threads_from);
  const double t_linkage = seconds_since(t);
  const double c_linkage = cpu_seconds() - c;
  c = cpu_seconds();

  // The rest of learn_region: cuts 2..16, silhouettes, Eq. 4-8 per cluster.
  t = std::chrono::steady_clock::now();
  fapx::RegionSamples samples;
  samples.values = x;
  samples.track.assign(static_cast<size_t>(n), 0);
  for (long i = 0; i < n; ++i) samples.frame.push_back(i);
  std::vector<std::vector<int>> cuts;
  for (size_t k = 16; k >= 2; --k)
    cuts.push_back(fapx::cut_linkage(merges, static_cast<size_t>(n), k));
  const std::vector<double> s = fapx::average_silhouettes(x, cuts);
  const double t_silhouette = seconds_since(t);
  const double c_silhouette = cpu_seconds() - c;

  const double wall = seconds_since(start);
  const double cpu = cpu_seconds() - cpu_start;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  double load[1] = {0};
  getloadavg(load, 1);
  std::printf(
      "%6ld samples x 8 FAPs: %6.2f s wall, %6.2f s CPU; wall/CPU s: distances %.2f/%.2f, "
      "UPGMA %.2f/%.2f, cuts+silhouettes %.2f/%.2f; peak RSS %.0f MB (distance matrix "
      "%.0f MB, %.0f MB of it in huge pages); best silhouette %.3f; load average %.1f\n",
      n, wall, cpu, t_distances, c_distances, t_linkage, c_linkage, t_silhouette, c_silhouette,
      static_cast<double>(usage.ru_maxrss) / 1024.0,
      static_cast<double>(n) * static_cast<double>(n - 1) / 2 * 8 / 1048576.0, huge_pages,
      *std::max_element(s.begin(), s.end()), load[0]);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && (std::string(argv[1]) == "--write" || std::string(argv[1]) == "--linkage")) {
    const long n = std::atol(argv[2]);
    const SampleMatrix x = make_samples(n);
    std::ofstream out(argv[3]);
    out.precision(17);  // round-trip exact, so SciPy clusters the very same numbers
    if (std::string(argv[1]) == "--write") {
      for (long i = 0; i < n; ++i) {
        for (int k = 0; k < 8; ++k) out << (k ? "," : "") << x(i, k);
        out << "\n";
      }
    } else {
      out << fapx::linkage_csv(fapx::upgma_linkage(x));
    }
    return out ? 0 : 1;
  }
  std::vector<long> sizes;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--one-thread") {
      g_two_threads_from = SIZE_MAX;
    } else {
      sizes.push_back(std::atol(argv[i]));
    }
  }
  if (sizes.empty()) sizes = {20000, 50000};
  for (long n : sizes) {
    if (n < 2) {
      std::fprintf(stderr, "bench_learn: sizes must be >= 2\n");
      return 2;
    }
    // A process per size, so the peak memory printed is that size's own.
    const pid_t child = fork();
    if (child == 0) {
      run(n);
      std::_Exit(0);
    }
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::fprintf(stderr, "bench_learn: %ld samples failed (out of memory?)\n", n);
      return 1;
    }
  }
  return 0;
}
