// Benchmarks of the recogniser's core (Google Benchmark): make bench-core (one core), make
// bench-core-cores (the rows with a threads argument, on two cores).
//   features for a 640 x 480 frame, the receptive-field histograms on its grid (recursive and
//   exact) and the input bank made from them, with 1 and 2 OpenCV threads; one shape correlation on
//   that grid, and the same product through the windows' matrix; one loop iteration with
//   1, 30, 100 and 1000 learned views on that frame; one feed-forward match at 30 views as the
//   baseline; learning one view.
// Rows without a threads argument run with one OpenCV thread.
// Figures, not assertions: the machines are shared; compare within one run.
#include <benchmark/benchmark.h>

#include <map>
#include <random>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "neurodyn/core/bank.h"
#include "neurodyn/core/feedforward.h"
#include "neurodyn/core/recognizer.h"

namespace {

using namespace neurodyn;

// A textured frame with coloured blobs: features everywhere, as in a real scene.
cv::Mat frame(cv::Size size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> c(0, 255), x(0, size.width - 1), y(0, size.height - 1), r(8, 60);
  cv::Mat img(size, CV_8UC3, cv::Scalar(60, 70, 80));
  for (int i = 0; i < 60; ++i)
    cv::circle(img, {x(rng), y(rng)}, r(rng), cv::Scalar(c(rng), c(rng), c(rng)), cv::FILLED);
  for (int i = 0; i < 40; ++i)
    cv::line(img, {x(rng), y(rng)}, {x(rng), y(rng)}, cv::Scalar(c(rng), c(rng), c(rng)), 3);
  return img;
}

// `n` views learned from crops of random frames.
Memory memoryOf(int n) {
  Memory m;
  for (int i = 0; i < n; ++i)
    m.learn(frame({128, 128}, 1000 + i), "view" + std::to_string(i), {63.5, 63.5});
  return m;
}

const Memory& cachedMemory(int n) {
  static std::map<int, Memory> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, memoryOf(n)).first;
  return it->second;
}

// OpenCV's thread count for one benchmark, one again afterwards.
struct Threads {
  explicit Threads(const benchmark::State& state) { cv::setNumThreads(static_cast<int>(state.range(0))); }
  ~Threads() { cv::setNumThreads(1); }
};

void BM_Features640x480(benchmark::State& state) {
  const Threads threads(state);
  const Params p;
  const cv::Mat img = frame({640, 480}, 1);
  for (auto _ : state) benchmark::DoNotOptimize(computeFeatures(img, p.features));
}
BENCHMARK(BM_Features640x480)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The receptive-field histograms and shape samples on the grid of a 640 x 480 frame's maps (what a
// new frame costs the recogniser besides its features) ...
void BM_GridHistograms640x480(benchmark::State& state) {
  const Threads threads(state);
  const Params p;
  const FeatureMaps maps = computeFeatures(frame({640, 480}, 10), p.features);
  for (auto _ : state) benchmark::DoNotOptimize(sampleGrid(maps, p.histograms));
}
BENCHMARK(BM_GridHistograms640x480)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// ... and equation (1) exactly, the reference the recursive histograms are held to.
void BM_GridHistogramsExact640x480(benchmark::State& state) {
  const Threads threads(state);
  Params p;
  p.histograms.recursive_grid = false;
  const FeatureMaps maps = computeFeatures(frame({640, 480}, 10), p.features);
  for (auto _ : state) benchmark::DoNotOptimize(sampleGrid(maps, p.histograms));
}
BENCHMARK(BM_GridHistogramsExact640x480)->ArgName("threads")->Arg(1)->Unit(benchmark::kMillisecond);

// The input bank a new grid costs the loop: the histograms in their compared form and the shape
// samples scaled and squared, in the storage of the frame before.
void BM_InputBank640x480(benchmark::State& state) {
  const Threads threads(state);
  const Params p;
  const GridFeatures grid = sampleGrid(computeFeatures(frame({640, 480}, 10), p.features), p.histograms);
  InputBank in(grid, p);
  for (auto _ : state) {
    in.assign(grid, p);  // as the recogniser does for each new frame
    benchmark::DoNotOptimize(in.shape.data);
  }
}
BENCHMARK(BM_InputBank640x480)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// One shape product at every place of that grid: a dense 15 x 15 template correlated with the
// framed samples (arg 0), or the windows' matrix (made once, outside the timing) times it (arg 1).
void BM_ShapeCorrelation640x480(benchmark::State& state) {
  const Params p;
  const InputBank in(sampleGrid(computeFeatures(frame({640, 480}, 10), p.features), p.histograms), p);
  const Eigen::VectorXf t = Eigen::VectorXf::LinSpaced(in.cells * in.cells, 0.1f, 1.0f);
  RowMatrix patches;
  in.patchMatrix(patches);
  for (auto _ : state) {
    if (state.range(0) == 0) benchmark::DoNotOptimize(in.correlate(t));
    else benchmark::DoNotOptimize(Eigen::VectorXf(patches * t));
  }
}
BENCHMARK(BM_ShapeCorrelation640x480)->ArgName("matrix")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// One iteration on a new frame each time (the grid histograms are part of the cost) ...
void BM_IterationNewFrame(benchmark::State& state) {
  const Params p;
  const Memory& m = cachedMemory(static_cast<int>(state.range(0)));
  Recognizer rec(p);
  std::vector<FeatureMaps> maps;
  for (int i = 0; i < 4; ++i) maps.push_back(computeFeatures(frame({640, 480}, 10 + i), p.features));
  rec.step(maps[3], m, 0.04);  // the memory's bank is built once, outside the timing (BM_PrepareViews)
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(rec.step(maps[k++ % 4], m, 0.04));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_IterationNewFrame)->Arg(1)->Arg(30)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->Complexity();

// ... and the dynamics alone, iterating on the same frame (its grid computed once).
void BM_IterationSameFrame(benchmark::State& state) {
  Params p;
  p.dynamics.backprojection = false;
  const Memory& m = cachedMemory(static_cast<int>(state.range(0)));
  Recognizer rec(p);
  const FeatureMaps maps = computeFeatures(frame({640, 480}, 10), p.features);
  rec.step(maps, m, 0.04);  // bank and grid built once, outside the timing
  for (auto _ : state) benchmark::DoNotOptimize(rec.step(maps, m, 0.04));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_IterationSameFrame)->Arg(1)->Arg(30)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->Complexity();

// What a learn or load costs the next iteration: every view turned through all rotation steps.
// ... and looking for one named object (~find) among 30 learned views: the shift input compares the
// target turned by every rotation at every place. Arg 0: the same frame; 1: a new frame each time.
void BM_IterationFind30(benchmark::State& state) {
  Params p;
  p.dynamics.backprojection = false;
  const Memory& m = cachedMemory(30);
  Recognizer rec(p);
  rec.setTarget("view7", m);
  std::vector<FeatureMaps> maps;
  for (int i = 0; i < 4; ++i) maps.push_back(computeFeatures(frame({640, 480}, 10 + i), p.features));
  rec.step(maps[0], m, 0.04);
  const bool new_frame = state.range(0) != 0;
  int k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(rec.step(maps[new_frame ? k++ % 4 : 0], m, 0.04));
}
BENCHMARK(BM_IterationFind30)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_PrepareViews(benchmark::State& state) {
  const Params p;
  const Memory& m = cachedMemory(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    MemoryBank bank;
    bank.update(m, p);
    benchmark::DoNotOptimize(bank.templates.data());
  }
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_PrepareViews)->Arg(30)->Arg(1000)->Unit(benchmark::kMillisecond)->Complexity();

void BM_FeedForward30(benchmark::State& state) {
  const Params p;
  const Memory& m = cachedMemory(30);
  FeedForwardMatcher ff(p);
  const FeatureMaps maps = computeFeatures(frame({640, 480}, 10), p.features);
  for (auto _ : state) benchmark::DoNotOptimize(ff.match(maps, m));
}
BENCHMARK(BM_FeedForward30)->Unit(benchmark::kMillisecond);

void BM_LearnOneView(benchmark::State& state) {
  const Params p;
  const cv::Mat img = frame({640, 480}, 3);
  Memory m(p);
  for (auto _ : state) {
    m.learn(img, "x", {320, 240});
    if (m.size() > 1000) m.clear();
  }
}
BENCHMARK(BM_LearnOneView)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
