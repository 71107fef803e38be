// Frames per second of the renderer, alone and end to end (render + read-back + PNG encode +
// atomic write), at the frame sizes the issue names. The llvmpipe thread count is fixed per
// process: run with LP_NUM_THREADS=0/1/2 in the environment to compare (docs/rendering.md).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <memory>

#include "render/recorder.h"
#include "render/renderer.h"
#include "tests/render/test_scene.h"

namespace trackbench::render {
namespace {

std::filesystem::path bench_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "trackbench_render_bench" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// One renderer per MSAA setting (contexts are cheap; the llvmpipe screen is shared).
Renderer& renderer(int msaa = 4) {
  static std::map<int, std::unique_ptr<Renderer>> by_samples;
  auto& r = by_samples[msaa];
  if (!r) r = std::make_unique<Renderer>(testing::demo_robot(), msaa, RenderSettings{}.raster_threads);
  return *r;
}

// A mid-run frame of the circle.
SceneFrame typical_frame() { return testing::circle_frame(0.6, testing::circle()); }

// view 0: top (flat colours, the common case); 1: chase (lit faces, perspective grid).
Camera camera_for(int view, const SceneFrame& f, int w, int h) {
  if (view == 0) return fit_top_camera(scene_points(f), double(w) / h, 0.4);
  return chase_camera(f.link_poses.front(), 1.8, 1.0, 45.0, double(w) / h);
}

// Process CPU time (all threads, llvmpipe's included) is reported next to wall time: the
// machine is shared, and CPU per frame is what stays comparable under load.
void BM_RenderAndReadBack(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int msaa = static_cast<int>(state.range(2)), view = static_cast<int>(state.range(3));
  DrawOptions opts;
  opts.text = state.range(4) != 0;  // labels: legend names, title, scale bar, ticks
  opts.run_name = "polar";
  const SceneFrame f = typical_frame();
  const Camera cam = camera_for(view, f, w, h);
  Image img;
  renderer(msaa).render(f, cam, w, h, opts, &img);  // compile shaders, load glyphs outside the timing
  for (auto _ : state) {
    renderer(msaa).render(f, cam, w, h, opts, &img);
    benchmark::DoNotOptimize(img.rgb.data());
  }
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderAndReadBack)
    ->ArgNames({"w", "h", "msaa", "view", "text"})
    ->ArgsProduct({{640}, {480}, {0, 2, 4}, {0, 1}, {0, 1}})
    ->Args({1280, 720, 0, 0, 1})
    ->Args({1280, 720, 4, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// One PNG at 640x480 by one PngWriter, as an encoder thread does: view x deflate level x filter
// (0 none, 1 sub, 2 up, 3 paeth, 4 adaptive).
void BM_EncodeAndWrite(benchmark::State& state) {
  const int view = static_cast<int>(state.range(0));
  const int level = static_cast<int>(state.range(1));
  const auto filter = static_cast<PngFilter>(state.range(2));
  const SceneFrame f = typical_frame();
  const Image img = renderer().render(f, camera_for(view, f, 640, 480), 640, 480);
  const auto path = bench_dir("encode") / "frame.png";
  PngWriter writer({level, filter});
  for (auto _ : state) writer.write(path, img);
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["kB"] = double(std::filesystem::file_size(path)) / 1000.0;
}
BENCHMARK(BM_EncodeAndWrite)
    ->ArgNames({"view", "level", "filter"})
    ->ArgsProduct({{0, 1}, {0, 1, 3, 6}, {0, 1, 4}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The whole pipeline as the simulation sees it: add_frame for 120 frames, then finish (which
// waits for the encoders). Args: width, height, png level, encoder threads, MSAA samples.
void BM_RecorderFramesWritten(benchmark::State& state) {
  RenderSettings s;
  s.enabled = true;
  s.width = static_cast<int>(state.range(0));
  s.height = static_cast<int>(state.range(1));
  s.png_compression = static_cast<int>(state.range(2));
  s.encode_threads = static_cast<int>(state.range(3));
  s.msaa_samples = static_cast<int>(state.range(4));
  s.trajectory_width = s.trajectory_height = 16;  // keep the one-off image out of the figure
  constexpr int kFrames = 120;
  const auto ref = testing::circle();
  std::vector<SceneFrame> frames;
  for (int i = 0; i < kFrames; ++i) frames.push_back(testing::circle_frame(double(i) / kFrames, ref));
  std::uintmax_t bytes = 0;
  for (auto _ : state) {
    // Context creation is a once-per-run cost (about 50 ms); keep it out of the rate.
    state.PauseTiming();
    const auto dir = bench_dir("recorder");
    auto rec = std::make_unique<RunRecorder>(s, testing::demo_robot(), ref, dir);
    state.ResumeTiming();
    for (const auto& f : frames) rec->add_frame(f);
    rec->finish(frames.back());
    state.PauseTiming();
    rec.reset();
    bytes = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir / "frames")) bytes += e.file_size();
    state.ResumeTiming();
  }
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()) * kFrames, benchmark::Counter::kIsRate);
  state.counters["kB_per_frame"] = double(bytes) / kFrames / 1000.0;
}
BENCHMARK(BM_RecorderFramesWritten)
    ->ArgNames({"w", "h", "level", "threads", "msaa"})
    ->Args({640, 480, 1, 1, 0})
    ->Args({640, 480, 1, 1, 2})
    ->Args({640, 480, 1, 1, 4})
    ->Args({640, 480, 1, 2, 0})
    ->Args({640, 480, 6, 1, 0})
    ->Args({640, 480, 0, 1, 0})
    ->Args({1280, 720, 1, 1, 0})
    ->Args({1280, 720, 1, 1, 4})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->MinTime(2.0);

}  // namespace
}  // namespace trackbench::render

BENCHMARK_MAIN();
