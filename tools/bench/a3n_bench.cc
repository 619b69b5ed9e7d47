// Speed of the A3N networks on this machine's CPU: region proposal per frame (inference, both
// backbones, eager and channels-last), one training step, and the grasp net per fruit; see
// docs/benchmarks.md for the figures.
#include <benchmark/benchmark.h>

#include "perception/a3n/a3n_perception.h"
#include "perception/a3n/grasp_net.h"
#include "perception/a3n/rpn_net.h"

namespace {

using pomona::a3n::RpnConfig;
using pomona::a3n::RpnNet;

RpnNet MakeNet(const std::string& backbone, int size, bool channels_last) {
  RpnConfig c;
  c.backbone = backbone;
  c.input_size = size;
  torch::manual_seed(1);
  RpnNet net(c);
  if (channels_last) pomona::a3n::ToChannelsLast(*net);
  return net;
}

torch::Tensor Input(int batch, int size, bool channels_last) {
  torch::Tensor x = torch::randn({batch, 3, size, size});
  return channels_last ? x.contiguous(torch::MemoryFormat::ChannelsLast) : x;
}

void Inference(benchmark::State& state, const std::string& backbone, bool channels_last, bool fused) {
  const int size = static_cast<int>(state.range(0));
  RpnNet net = MakeNet(backbone, size, false);
  net->eval();
  if (fused) pomona::a3n::FuseForInference(net);
  if (channels_last) pomona::a3n::ToChannelsLast(*net);
  torch::NoGradGuard guard;
  const torch::Tensor x = Input(1, size, channels_last);
  int64_t params = 0;
  for (const auto& p : net->parameters()) params += p.numel();
  state.counters["parameters"] = static_cast<double>(params);
  for (int i = 0; i < 2; ++i) net->forward(x);  // warm-up
  for (auto _ : state) {
    auto out = net->forward(x);
    benchmark::DoNotOptimize(out.protos.data_ptr());
  }
}

void TrainStep(benchmark::State& state, bool channels_last) {
  const int size = static_cast<int>(state.range(0));
  RpnNet net = MakeNet("mobilenet_v2", size, channels_last);
  net->train();
  torch::optim::Adam optim(net->parameters(), torch::optim::AdamOptions(1e-3));
  const torch::Tensor x = Input(4, size, channels_last);
  std::vector<pomona::a3n::RpnTarget> targets(4);
  for (auto& t : targets) {
    t.boxes = torch::tensor({40.f, 40.f, 90.f, 95.f, 200.f, 100.f, 230.f, 128.f}).view({2, 4});
    t.labels = torch::zeros({2}, torch::kLong);
    t.masks = torch::rand({2, size / 4, size / 4});
  }
  for (auto _ : state) {
    auto out = net->forward(x);
    auto l = pomona::a3n::ComputeLosses(out, net->anchors(), targets);
    optim.zero_grad();
    l.total.backward();
    optim.step();
  }
  state.counters["images/s"] = benchmark::Counter(4.0 * state.iterations(), benchmark::Counter::kIsRate);
}

// The grasp net on `fruit` fruit at once (two sets of 256 points each), on `threads` libtorch
// threads (A3nGraspEstimator: one thread, a frame's fruit in batches of up to 8).
void GraspForward(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  const int64_t fruit = state.range(1);
  torch::manual_seed(1);
  pomona::a3n::GraspNet net(pomona::a3n::GraspConfig{});
  net->eval();
  torch::NoGradGuard guard;
  const torch::Tensor f = torch::randn({fruit, 3, 256}), e = torch::randn({fruit, 3, 256});
  for (auto _ : state) {
    auto out = net->forward(f, e);
    benchmark::DoNotOptimize(out.euler.data_ptr());
  }
  state.SetItemsProcessed(fruit * static_cast<int64_t>(state.iterations()));  // fruit per second
  torch::set_num_threads(2);
}

void Setup() { pomona::a3n::TuneTorchForCpu(2); }

}  // namespace

// As A3nDetector runs it: batch norm folded, channels-last.
BENCHMARK_CAPTURE(Inference, mobilenet_v2_fused_channels_last, std::string("mobilenet_v2"), true, true)
    ->Arg(416)->Arg(320)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Inference, mobilenet_v2_channels_last, std::string("mobilenet_v2"), true, false)
    ->Arg(416)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Inference, mobilenet_v2_eager, std::string("mobilenet_v2"), false, false)
    ->Arg(416)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Inference, resnet50_fused_channels_last, std::string("resnet50"), true, true)
    ->Arg(416)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(TrainStep, channels_last, true)->Arg(416)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(TrainStep, eager, false)->Arg(416)->Unit(benchmark::kMillisecond)->Iterations(5);

BENCHMARK(GraspForward)->ArgNames({"threads", "fruit"})->Args({1, 1})->Args({2, 1})->Args({1, 4})->Args({1, 8})
    ->Args({1, 32})->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  Setup();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
