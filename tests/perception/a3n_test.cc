#include <gtest/gtest.h>

#include <Eigen/LU>

#include <unistd.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>

#include "common/grasp_geometry.h"
#include "perception/a3n/evaluation.h"
#include "perception/a3n/grasp_net.h"
#include "perception/a3n/model_file.h"
#include "perception/a3n/rpn_net.h"
#include "perception/a3n/training.h"
#include "perception/point_cloud.h"

namespace pomona::a3n {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("pomona_a3n_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(A3nBoxesTest, IouEncodeDecodeAndFastNms) {
  const torch::Tensor a = torch::tensor({0.f, 0.f, 10.f, 10.f}).view({1, 4});
  const torch::Tensor b = torch::tensor({5.f, 0.f, 15.f, 10.f, 20.f, 20.f, 30.f, 30.f}).view({2, 4});
  const torch::Tensor iou = BoxIou(a, b);
  EXPECT_NEAR(iou[0][0].item<float>(), 50.0 / 150.0, 1e-6);
  EXPECT_NEAR(iou[0][1].item<float>(), 0.0, 1e-6);

  const torch::Tensor anchors = torch::tensor({10.f, 10.f, 16.f, 16.f, 40.f, 30.f, 24.f, 24.f}).view({2, 4});
  const torch::Tensor boxes = torch::tensor({3.f, 4.f, 19.f, 14.f, 30.f, 22.f, 52.f, 41.f}).view({2, 4});
  const torch::Tensor back = DecodeBoxes(EncodeBoxes(boxes, anchors), anchors);
  EXPECT_LT((back - boxes).abs().max().item<float>(), 1e-4);

  // Boxes 0 and 1 overlap by IoU 0.82, 2 stands apart, 3 overlaps 0 by 0.43 and 1 by 0.54: 1 is
  // suppressed by 0, and fast NMS still lets 1 suppress 3 (it uses the whole upper triangle).
  const torch::Tensor nb = torch::tensor({0.f, 0.f, 10.f, 10.f,  1.f, 0.f, 11.f, 10.f,  50.f, 50.f, 60.f, 60.f,
                                          4.f, 0.f, 14.f, 10.f})
                               .view({4, 4});
  const torch::Tensor scores = torch::tensor({0.9f, 0.8f, 0.7f, 0.6f});
  const torch::Tensor keep = FastNms(nb, scores, 0.5);
  ASSERT_EQ(keep.size(0), 2);
  EXPECT_EQ(keep[0].item<int64_t>(), 0);
  EXPECT_EQ(keep[1].item<int64_t>(), 2);
  // Scores out of order: the best comes first.
  const torch::Tensor keep2 = FastNms(nb, torch::tensor({0.1f, 0.8f, 0.7f, 0.05f}), 0.5);
  ASSERT_EQ(keep2.size(0), 2);
  EXPECT_EQ(keep2[0].item<int64_t>(), 1);
  EXPECT_EQ(keep2[1].item<int64_t>(), 2);
}

TEST(A3nMasksTest, AssemblyIsSigmoidOfPrototypesTimesCoefficientsCroppedByTheBox) {
  // Two prototypes on a 4 x 6 grid: p0 = column index, p1 = 1.
  torch::Tensor protos = torch::zeros({4, 6, 2});
  for (int x = 0; x < 6; ++x) protos.select(1, x).select(1, 0).fill_(static_cast<float>(x));
  protos.select(2, 1).fill_(1.0);
  const torch::Tensor coeffs = torch::tensor({1.f, -2.f, 0.f, 0.f}).view({2, 2});
  const torch::Tensor boxes = torch::tensor({1.f, 0.f, 4.f, 3.f, 0.f, 0.f, 6.f, 4.f}).view({2, 4});
  const torch::Tensor m = AssembleMasks(protos, coeffs, boxes);
  ASSERT_EQ(m.sizes(), (std::vector<int64_t>{2, 4, 6}));
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 6; ++x) {
      const bool inside = x >= 1 && x < 4 && y < 3;  // pixel centres x + 0.5 in [1, 4), y + 0.5 in [0, 3)
      const double want = inside ? 1.0 / (1.0 + std::exp(-(x - 2.0))) : 0.0;
      EXPECT_NEAR(m[0][y][x].item<float>(), want, 1e-6) << x << "," << y;
      EXPECT_NEAR(m[1][y][x].item<float>(), 0.5, 1e-6);  // zero coefficients: 0.5 over the whole box
    }
  }
  // The logits Decode hands on: the same products, uncropped (x - 2 everywhere for the first).
  const torch::Tensor logits = MaskLogits(protos, coeffs);
  ASSERT_EQ(logits.sizes(), m.sizes());
  for (int x = 0; x < 6; ++x) EXPECT_NEAR(logits[0][3][x].item<float>(), x - 2.0, 1e-6);
  EXPECT_TRUE(torch::allclose(CropMasks(torch::sigmoid(logits), boxes), m));
}

// An output that matches one ground-truth box on anchor 0 exactly: confidence, box and class
// losses vanish; the mask loss is the known squared error.
TEST(A3nLossTest, KnownInputsGiveKnownLosses) {
  const torch::Tensor anchors = torch::tensor({20.f, 20.f, 16.f, 16.f, 60.f, 60.f, 16.f, 16.f, 100.f, 100.f, 16.f, 16.f,
                                               140.f, 140.f, 16.f, 16.f})
                                    .view({4, 4});
  RpnOutput out;
  out.conf = torch::tensor({30.f, -30.f, -30.f, -30.f}).view({1, 4});
  out.boxes = torch::zeros({1, 4, 4});
  out.classes = torch::full({1, 4, 1}, 30.f);
  out.coeffs = torch::zeros({1, 4, 1});      // mask = sigmoid(0) = 0.5 everywhere in the box
  out.protos = torch::ones({1, 40, 40, 1});  // 160 px input, stride 4
  RpnTarget t;
  t.boxes = torch::tensor({12.f, 12.f, 28.f, 28.f}).view({1, 4});
  t.labels = torch::zeros({1}, torch::kLong);
  t.masks = torch::zeros({1, 40, 40});
  t.masks[0].narrow(0, 3, 4).narrow(1, 3, 2).fill_(1.0);  // half the 4 x 4 box cells are fruit
  const RpnLosses l = ComputeLosses(out, anchors, {t});
  EXPECT_LT(l.conf.item<float>(), 1e-9);
  EXPECT_LT(l.box.item<float>(), 1e-9);
  EXPECT_LT(l.cls.item<float>(), 1e-9);
  EXPECT_NEAR(l.mask.item<float>(), 0.25, 1e-6);  // (0.5 - 1)^2 and (0.5 - 0)^2 alike, per box cell
  EXPECT_NEAR(l.total.item<float>(), 2.5 * 0.25, 1e-5);

  // A confident miss costs: the matched anchor says "no fruit", an empty one says "fruit".
  out.conf = torch::tensor({-2.f, 2.f, -30.f, -30.f}).view({1, 4});
  const RpnLosses bad = ComputeLosses(out, anchors, {t});
  // Positive: -log(sigmoid(-2)); hard negatives (3 per positive): anchor 1 and two at -30.
  const double want = std::log1p(std::exp(2.0)) + std::log1p(std::exp(2.0)) + 2 * std::log1p(std::exp(-30.0));
  EXPECT_NEAR(bad.conf.item<float>(), want, 1e-4);
  // A shifted box: the smooth-L1 of its encoded offset.
  out.boxes = torch::zeros({1, 4, 4});
  out.boxes[0][0][0] = 0.5;  // 0.5 * 0.1 * 16 = 0.8 px off in x; smooth-L1(0.5) = 0.125
  const RpnLosses shifted = ComputeLosses(out, anchors, {t});
  EXPECT_NEAR(shifted.box.item<float>(), 0.125, 1e-6);
  // The weights scale each term of the total only (pomona train rpn --box-weight).
  LossWeights w;
  w.box = 2.0;
  const RpnLosses heavier = ComputeLosses(out, anchors, {t}, w);
  EXPECT_NEAR(heavier.box.item<float>(), 0.125, 1e-6);
  EXPECT_NEAR(heavier.total.item<float>() - shifted.total.item<float>(), 0.125, 1e-5);
}

// A tiny net on a synthetic scene (two red discs on green) learns: the loss falls.
TEST(A3nTrainingTest, AFewStepsOfTheRpnLowerItsLoss) {
  torch::manual_seed(3);
  RpnConfig c;
  c.width = 0.35;
  c.input_size = 64;
  c.prototypes = 4;
  c.neck_channels = 16;
  RpnNet net(c);
  torch::Tensor img = torch::zeros({64, 64, 3}, torch::kUInt8);
  img.select(2, 1).fill_(150);
  RpnTarget t;
  t.boxes = torch::tensor({8.f, 10.f, 24.f, 26.f, 36.f, 30.f, 56.f, 50.f}).view({2, 4});
  t.labels = torch::zeros({2}, torch::kLong);
  t.masks = torch::zeros({2, 16, 16});
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      for (int k = 0; k < 2; ++k) {
        const float cx = (t.boxes[k][0].item<float>() + t.boxes[k][2].item<float>()) / 2;
        const float cy = (t.boxes[k][1].item<float>() + t.boxes[k][3].item<float>()) / 2;
        const float r = (t.boxes[k][2].item<float>() - t.boxes[k][0].item<float>()) / 2;
        if ((x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy) < r * r) {
          img[y][x] = torch::tensor({200, 30, 30}, torch::kUInt8);
          t.masks[k][y / 4][x / 4] = 1.0;
        }
      }
    }
  }
  const torch::Tensor batch = torch::stack({Normalise(img), Normalise(img)});
  torch::optim::Adam optim(net->parameters(), torch::optim::AdamOptions(1e-3));
  double first = 0, last = 0;
  for (int i = 0; i < 40; ++i) {
    const RpnLosses l = ComputeLosses(net->forward(batch), net->anchors(), {t, t});
    optim.zero_grad();
    l.total.backward();
    optim.step();
    (i == 0 ? first : last) = l.total.item<double>();
  }
  EXPECT_LT(last, 0.5 * first) << "first " << first << " last " << last;
}

// Found by the model_file fuzz target: damaged archives that crash libtorch's reader, ask it for
// 28 GB, or make it leak. Each is named as unusable; none ends the process.
TEST(A3nModelFileTest, ArchivesThatCrashTheReaderAreNamedNotFatal) {
  const fs::path dir = fs::path(POMONA_SOURCE_DIR) / "tests/fuzz/model_file/crashes";
  for (const char* name : {"segv_in_script_parser", "oom_record_size", "leak_in_reader"}) {
    SCOPED_TRACE(name);
    try {
      LoadRpn((dir / name).string());
      ADD_FAILURE() << "a damaged file loaded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("is not a usable A3N RPN model"), std::string::npos) << e.what();
    }
  }
}

// The child that reads a model file is forked from a process whose OpenMP pool is already
// running (a net ran before): it must read on its own thread, not wait for the pool's threads,
// which fork() leaves behind.
TEST(A3nModelFileTest, TheCheckingChildReadsAfterTheThreadPoolHasRun) {
  torch::set_num_threads(2);
  EXPECT_GT(torch::ones({1 << 22}).mul(2.0).sum().item<double>(), 0.0);  // the pool runs
  const detail::ChildRead got = detail::ReadInAChild(
      [] {
        const torch::Tensor big = torch::zeros({1 << 22});  // filled in parallel when it may be
        return std::to_string(big.numel());
      },
      20000);
  EXPECT_EQ(got.outcome, detail::ChildRead::Outcome::kRead) << "the child waited for the parent's thread pool";
  EXPECT_EQ(got.text, std::to_string(1 << 22));
}

// What the child returns comes back whole however large (a pipe holds 64 kB); what it throws
// comes back as its message; a child that crashes or hangs is named, and ends nothing here.
TEST(A3nModelFileTest, TheChildsAnswerItsErrorItsCrashAndItsSilenceAreToldApart) {
  using Outcome = detail::ChildRead::Outcome;
  std::string big(5 << 20, '\0');
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>((i * 2654435761u) >> 13);
  const detail::ChildRead answer = detail::ReadInAChild([&] { return big; });
  EXPECT_EQ(answer.outcome, Outcome::kRead);
  EXPECT_TRUE(answer.text == big) << answer.text.size() << " bytes came back of " << big.size();

  const detail::ChildRead threw = detail::ReadInAChild([]() -> std::string { throw std::runtime_error("bad header"); });
  EXPECT_EQ(threw.outcome, Outcome::kThrew);
  EXPECT_EQ(threw.text, "bad header");

  const detail::ChildRead crashed = detail::ReadInAChild([]() -> std::string {
    std::raise(SIGSEGV);
    return "";
  });
  EXPECT_EQ(crashed.outcome, Outcome::kCrashed);
  // "crashed the reader (Segmentation fault)"; under AddressSanitizer, whose handler reports the
  // fault and exits, "failed (exit 1)".
  EXPECT_NE(crashed.text.find("reading it"), std::string::npos) << crashed.text;

  const detail::ChildRead hung = detail::ReadInAChild([]() -> std::string {
    ::pause();
    return "";
  }, 200);
  EXPECT_EQ(hung.outcome, Outcome::kNoChild);
}

// A file loaded before is not read again while it is the same file; one written over it is.
TEST(A3nModelFileTest, ALoadedFileIsRecalledUntilItIsWrittenAgain) {
  const fs::path d = TempDir("recall");
  const std::string path = (d / "rpn.pt").string();
  RpnConfig c;
  c.width = 0.35;
  c.input_size = 64;
  c.neck_channels = 16;
  torch::NoGradGuard guard;
  const torch::Tensor x = torch::randn({1, 3, 64, 64});
  auto saved = [&](int seed) {
    torch::manual_seed(seed);
    RpnNet net(c);
    net->eval();
    SaveRpn(net, path);
    return net->forward(x).protos;
  };
  const torch::Tensor first = saved(5);
  EXPECT_FALSE(detail::RecalledPack(detail::StampOf(path)).has_value());
  EXPECT_TRUE(torch::equal(LoadRpn(path)->forward(x).protos, first));
  EXPECT_TRUE(detail::RecalledPack(detail::StampOf(path)).has_value());
  EXPECT_TRUE(torch::equal(LoadRpn(path)->forward(x).protos, first));  // recalled: the same net

  const torch::Tensor second = saved(6);
  ASSERT_FALSE(torch::allclose(first, second));
  EXPECT_FALSE(detail::RecalledPack(detail::StampOf(path)).has_value()) << "a new file under the old name";
  EXPECT_TRUE(torch::equal(LoadRpn(path)->forward(x).protos, second));
}

TEST(A3nModelFileTest, SaveLoadRoundTripsAndBadFilesAreNamed) {
  const fs::path d = TempDir("files");
  RpnConfig c;
  c.width = 0.35;
  c.input_size = 64;
  c.neck_channels = 16;
  c.proto_source = "c3";
  torch::manual_seed(5);
  RpnNet net(c);
  net->eval();
  const std::string path = (d / "rpn.pt").string();
  SaveRpn(net, path);
  RpnNet back = LoadRpn(path);
  EXPECT_EQ(back->config().proto_source, "c3");
  torch::NoGradGuard guard;
  const torch::Tensor x = torch::randn({1, 3, 64, 64});
  EXPECT_TRUE(torch::allclose(net->forward(x).protos, back->forward(x).protos));

  GraspConfig gc;
  gc.fruit_points = gc.env_points = 32;
  GraspNet g(gc);
  g->eval();
  const std::string gpath = (d / "grasp.pt").string();
  SaveGrasp(g, gpath);
  GraspNet gback = LoadGrasp(gpath);
  const torch::Tensor f = torch::randn({2, 3, 32}), e = torch::randn({2, 3, 32});
  EXPECT_TRUE(torch::allclose(g->forward(f, e).euler, gback->forward(f, e).euler));

  std::ofstream(d / "corrupt.pt") << "not a model";
  try {
    LoadRpn((d / "corrupt.pt").string());
    FAIL() << "a corrupt file loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt.pt"), std::string::npos) << e.what();
  }
  // Folding the batch norms changes nothing but rounding (after a training step, so that the
  // running statistics are not the identity).
  {
    torch::AutoGradMode train_mode(true);
    net->train();
    net->forward(torch::randn({2, 3, 64, 64}) * 2 + 1);
    net->eval();
    const RpnOutput before = net->forward(x);
    FuseForInference(net);
    const RpnOutput after = net->forward(x);
    EXPECT_LT((before.conf - after.conf).abs().max().item<float>(), 1e-3);
    EXPECT_LT((before.protos - after.protos).abs().max().item<float>(), 1e-3);
    EXPECT_GT(before.conf.abs().max().item<float>(), 0.1);
  }
  EXPECT_THROW(LoadRpn((d / "missing.pt").string()), std::runtime_error);
  EXPECT_THROW(LoadRpn(gpath), std::runtime_error);  // a grasp model is not an RPN
}

TEST(A3nInputToneTest, DarkFramesAreLiftedToTheTargetAndBrightOnesAreUntouched) {
  // The gamma that takes the mean to the target, clamped at kMinInputGamma; off or above: 1.
  EXPECT_DOUBLE_EQ(InputToneGamma(40.0, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(InputToneGamma(150.0, 110.0), 1.0);
  EXPECT_NEAR(std::pow(60.0 / 255.0, InputToneGamma(60.0, 110.0)) * 255.0, 110.0, 1e-9);
  EXPECT_DOUBLE_EQ(InputToneGamma(5.0, 110.0), kMinInputGamma);
  EXPECT_DOUBLE_EQ(InputToneGamma(0.0, 110.0), kMinInputGamma);

  // A uniform grey frame of 60: lifted to 110 (so the normalised value is that of 110), one of
  // 180 the same with the tone on or off.
  auto normalised_red = [](std::uint8_t grey, double tone) {
    const torch::Tensor img = torch::full({8, 8, 3}, grey, torch::kUInt8);
    return Normalise(img, tone)[0][0][0].item<double>();
  };
  const double at110 = (110.0 / 255.0 - 0.485) / 0.229;
  EXPECT_NEAR(normalised_red(60, 110.0), at110, 1e-5);
  EXPECT_NEAR(normalised_red(110, 0.0), at110, 1e-5);
  EXPECT_DOUBLE_EQ(normalised_red(180, 110.0), normalised_red(180, 0.0));

  // The tone is part of the model file; one without the key has none.
  RpnConfig c;
  c.input_tone = 110.0;
  EXPECT_DOUBLE_EQ(RpnConfig::FromJson(c.ToJson()).input_tone, 110.0);
  EXPECT_DOUBLE_EQ(RpnConfig::FromJson(RpnConfig().ToJson()).input_tone, 0.0);
  c.input_tone = 300.0;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
}

TEST(A3nInputToneTest, NormaliseIsTheImageNetFormulaLaidOutChannelsLast) {
  // The detector's one-pass path against the formula in torch's own operations, to the bit.
  torch::manual_seed(3);
  const torch::Tensor img = torch::randint(0, 256, {12, 17, 3}, torch::kUInt8);
  const torch::Tensor mean = torch::tensor({0.485f, 0.456f, 0.406f}).view({3, 1, 1});
  const torch::Tensor spread = torch::tensor({0.229f, 0.224f, 0.225f}).view({3, 1, 1});
  const torch::Tensor expected = (img.permute({2, 0, 1}).to(torch::kFloat) / 255.0 - mean) / spread;
  const torch::Tensor x = Normalise(img);
  ASSERT_EQ(x.sizes(), expected.sizes());
  EXPECT_TRUE(torch::equal(x, expected));
  EXPECT_TRUE(x.unsqueeze(0).is_contiguous(torch::MemoryFormat::ChannelsLast));
}

TEST(A3nGraspTest, EulerAnglesRoundTripAndTheOutputIsLimited) {
  for (double alpha : {-0.7, -0.2, 0.0, 0.3, 0.78}) {
    for (double beta : {-0.6, 0.0, 0.5}) {
      const Eigen::Vector3d a = ApproachFromEuler(alpha, beta);
      EXPECT_NEAR(a.norm(), 1.0, 1e-12);
      const auto e = ApproachEuler(a);
      EXPECT_NEAR(e[0], alpha, 1e-9);
      EXPECT_NEAR(e[1], beta, 1e-9);
    }
  }
  GraspConfig gc;
  gc.fruit_points = gc.env_points = 32;
  torch::manual_seed(2);
  GraspNet g(gc);
  g->eval();
  torch::NoGradGuard guard;
  const GraspOutput out = g->forward(torch::randn({4, 3, 32}) * 100, torch::randn({4, 3, 32}) * 100);
  EXPECT_LE(out.euler.abs().max().item<float>(), M_PI / 4 + 1e-6);
  ASSERT_EQ(out.centre_cm.sizes(), (std::vector<int64_t>{4, 3}));
}

TEST(A3nGraspTest, TheViewFrameLooksAlongTheLineOfSight) {
  EXPECT_TRUE(ViewRotation({0, 0, 0.7}).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.3, -0.2, 0.6), Eigen::Vector3d(-0.4, 0.3, 0.5)}) {
    const Eigen::Matrix3d R = ViewRotation(p);
    EXPECT_TRUE((R * R.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_TRUE((R * p.normalized()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
    EXPECT_NEAR((R.transpose() * Eigen::Vector3d::UnitX()).y(), 0.0, 1e-12);  // x stays level with the camera's x
  }
  // Points sampled from a cloud come back centred and rotated: the centroid sits at the origin.
  std::vector<Eigen::Vector3d> fruit;
  for (int i = 0; i < 40; ++i) fruit.emplace_back(0.3 + 0.01 * (i % 7), -0.2 + 0.01 * (i / 7), 0.6);
  GraspConfig gc;
  gc.fruit_points = gc.env_points = 32;
  const GraspPoints g = PrepareGraspPoints(fruit, {}, gc);
  ASSERT_TRUE(g.fruit.defined());
  EXPECT_LT(g.env.abs().max().item<float>(), 1e-6);  // no obstacles: the centroid repeated
  EXPECT_TRUE(g.R_VC.isApprox(ViewRotation(g.centroid_C), 1e-12));
}

// The near cap of a 4 cm apple `z` m ahead, sampled every `spacing` m, with Gaussian depth noise
// of `sigma` m; `share` of its points replaced by outliers as eval's robustness table does
// (Degrade).
std::vector<Eigen::Vector3d> NoisyCap(double z, double spacing, double sigma, double share, Rng& rng) {
  const double r = 0.04;
  std::vector<Eigen::Vector3d> out;
  for (double x = -r; x <= r; x += spacing)
    for (double y = -r; y <= r; y += spacing)
      if (x * x + y * y < r * r) out.emplace_back(x, y, z - std::sqrt(r * r - x * x - y * y) + rng.Normal(0, sigma));
  return Degrade(out, 0.0, share, rng);
}

// Of the voxels, the share farther than `d` m from the cap's sphere.
double ShareOff(const std::vector<Eigen::Vector3d>& voxels, double z, double d) {
  int off = 0;
  for (const auto& p : voxels) off += std::abs((p - Eigen::Vector3d(0, 0, z)).norm() - 0.04) > d;
  return static_cast<double>(off) / static_cast<double>(voxels.size());
}

// A far fruit (1.5 m: a depth pixel every 2.5 mm, 6 mm of depth noise) with 40 % outliers: its
// thin surface lets many outliers pass a filter needing 2 points round each; FruitVoxels needs
// 4 and keeps far fewer. A sparse set that needing 4 would empty still gets its voxels.
TEST(A3nGraspTest, FruitVoxelsDropTheStraysRoundAThinSurfaceAndKeepASparseOne) {
  Rng rng(21);
  auto lenient = [](const std::vector<Eigen::Vector3d>& p) {
    return VoxelDownsample(WithoutSparseOutliers(p, 0.005, 0.15, 2), 0.005);
  };
  const std::vector<Eigen::Vector3d> far = NoisyCap(1.5, 0.0025, 0.006, 0.4, rng);
  const auto loose = lenient(far), strict = FruitVoxels(far);
  // Voxels more than 12 mm (2 sigma) off the sphere: 6.0 % needing 2, 2.3 % needing 4 (seed 21).
  const double before = ShareOff(loose, 1.5, 0.012), after = ShareOff(strict, 1.5, 0.012);
  EXPECT_GT(before, 0.04);
  EXPECT_LT(after, 0.4 * before) << after << " before " << before;
  // The surface stays: the strict set has (nearly) every on-surface voxel of the loose one.
  const double on_loose = (1.0 - before) * loose.size(), on_strict = (1.0 - after) * strict.size();
  EXPECT_GT(on_strict, 0.95 * on_loose);
  // A clean surface loses nothing more than needing 2 loses.
  const std::vector<Eigen::Vector3d> clean = NoisyCap(1.5, 0.0025, 0.006, 0.0, rng);
  EXPECT_GE(FruitVoxels(clean).size(), 0.97 * lenient(clean).size());
  // Points 9 mm apart: needing 4 leaves fewer than the net takes, so FruitVoxels needs 2.
  const std::vector<Eigen::Vector3d> sparse = NoisyCap(1.5, 0.009, 0.0, 0.0, rng);
  EXPECT_LT(VoxelDownsample(WithoutSparseOutliers(sparse, 0.005, 0.15, 4), 0.005).size(), kMinFruitVoxels);
  EXPECT_GE(FruitVoxels(sparse).size(), kMinFruitVoxels);
  EXPECT_EQ(FruitVoxels(sparse), lenient(sparse));
}

// Points of spheres seen from the camera: the centre lies behind the visible cap by a known
// offset; a few steps of the grasp net reduce the error.
TEST(A3nGraspTest, AFewStepsOfTheGraspNetLowerItsLoss) {
  GraspConfig gc;
  gc.fruit_points = gc.env_points = 64;
  torch::manual_seed(4);
  GraspNet g(gc);
  Rng rng(11);
  std::vector<torch::Tensor> fruit, env, centre, euler;
  for (int i = 0; i < 32; ++i) {
    const Eigen::Vector3d c(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), rng.Uniform(0.4, 0.8));
    const double r = rng.Uniform(0.035, 0.045);
    std::vector<Eigen::Vector3d> pts, obst;
    for (int k = 0; k < 300; ++k) {
      Eigen::Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
      d.normalize();
      if (d.z() > 0) d.z() = -d.z();  // the half facing the camera
      pts.push_back(c + r * d);
      obst.push_back(c + Eigen::Vector3d(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), 0.1));
    }
    const GraspPoints p = PrepareGraspPoints(pts, obst, gc, &rng);
    fruit.push_back(p.fruit);
    env.push_back(p.env);
    const Eigen::Vector3d off = (c - p.centroid_C) * 100.0;
    centre.push_back(torch::tensor({static_cast<float>(off.x()), static_cast<float>(off.y()), static_cast<float>(off.z())}));
    euler.push_back(torch::tensor({0.1f, -0.2f, 0.f}));
  }
  const torch::Tensor F = torch::stack(fruit), E = torch::stack(env), C = torch::stack(centre), A = torch::stack(euler);
  torch::optim::Adam optim(g->parameters(), torch::optim::AdamOptions(1e-3));
  double first = 0, last = 0;
  for (int i = 0; i < 30; ++i) {
    const GraspLosses l = ComputeGraspLosses(g->forward(F, E), C, A);
    optim.zero_grad();
    l.total.backward();
    optim.step();
    (i == 0 ? first : last) = l.total.item<double>();
  }
  EXPECT_LT(last, 0.5 * first) << "first " << first << " last " << last;
}

// A foliage subnet grown onto a net answers as that net did (its head inputs start at zero);
// trained where only the leaves tell the answer (the fruit and wood the same in every sample,
// the approach turned 0.3 rad away from the side the leaves are on), it learns what the paper's
// two subnets cannot.
TEST(A3nGraspTest, AFoliageSubnetStartsAsTheNetItGrewFromAndLearnsFromTheLeaves) {
  GraspConfig gc;
  gc.fruit_points = gc.env_points = 64;
  EXPECT_EQ(GraspConfig::FromJson(gc.ToJson()).foliage_points, 0);
  GraspConfig with = gc;
  with.foliage_points = 48;
  EXPECT_EQ(GraspConfig::FromJson(with.ToJson()).foliage_points, 48);
  EXPECT_EQ(GraspConfig::FromJson(R"({"kind": "a3n_grasp", "fruit_points": 64, "env_points": 64, "features": 256})")
                .foliage_points,
            0);  // files written before the key
  with.foliage_points = 8;
  EXPECT_THROW(with.Validate(), std::invalid_argument);

  torch::manual_seed(5);
  GraspNet base(gc);
  Rng rng(12);
  // One fruit for all: its visible cap 0.6 m ahead; leaves 10 cm to one side of it.
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < 300; ++k) {
    Eigen::Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
    d.normalize();
    pts.push_back(Eigen::Vector3d(0, 0, 0.6) + 0.04 * (d.z() > 0 ? Eigen::Vector3d(d.x(), d.y(), -d.z()) : d));
  }
  std::vector<torch::Tensor> fruit, env, leaves, centre, euler;
  for (int i = 0; i < 32; ++i) {
    const double side = i % 2 ? 1.0 : -1.0;
    std::vector<Eigen::Vector3d> foliage;
    for (int k = 0; k < 80; ++k) {
      foliage.emplace_back(side * 0.1 + rng.Uniform(-0.03, 0.03), rng.Uniform(-0.05, 0.05), 0.58 + rng.Uniform(-0.03, 0.03));
    }
    GraspConfig c3 = gc;
    c3.foliage_points = 48;
    const GraspPoints p = PrepareGraspPoints(pts, {}, c3, nullptr, foliage);
    ASSERT_EQ(p.foliage.sizes(), (std::vector<int64_t>{3, 48}));
    EXPECT_FALSE(PrepareGraspPoints(pts, {}, gc, nullptr, foliage).foliage.defined());
    fruit.push_back(p.fruit);
    env.push_back(p.env);
    leaves.push_back(p.foliage);
    centre.push_back(torch::zeros({3}));
    euler.push_back(torch::tensor({0.f, static_cast<float>(-0.3 * side), 0.f}));
  }
  const torch::Tensor F = torch::stack(fruit), E = torch::stack(env), L = torch::stack(leaves),
                      C = torch::stack(centre), A = torch::stack(euler);
  GraspNet grown = WithFoliage(base, 48);
  EXPECT_EQ(grown->config().foliage_points, 48);
  EXPECT_THROW(WithFoliage(grown, 48), std::invalid_argument);
  {
    base->eval();
    grown->eval();
    torch::NoGradGuard guard;
    const GraspOutput a = base->forward(F, E), b = grown->forward(F, E, L);
    EXPECT_TRUE(torch::allclose(a.euler, b.euler, 1e-5, 1e-6));
    EXPECT_TRUE(torch::allclose(a.centre_cm, b.centre_cm, 1e-5, 1e-5));
    EXPECT_EQ(b.feature_transforms.size(0), 3);
    EXPECT_THROW(grown->forward(F, E), std::invalid_argument);
  }
  auto train = [&](GraspNet& net, bool with_leaves) {
    net->train();
    torch::optim::Adam optim(net->parameters(), torch::optim::AdamOptions(1e-3));
    double last = 0;
    for (int i = 0; i < 40; ++i) {
      const GraspLosses l = ComputeGraspLosses(net->forward(F, E, with_leaves ? L : torch::Tensor()), C, A);
      optim.zero_grad();
      l.total.backward();
      optim.step();
      last = l.orientation.item<double>();
    }
    return last;
  };
  const double two = train(base, false), three = train(grown, true);
  // Two subnets can only answer the mean: smooth-L1 of 0.3 rad on one of three angles, 0.015.
  EXPECT_GT(two, 0.012);
  EXPECT_LT(three, 0.2 * two) << "two subnets " << two << ", with the foliage subnet " << three;
}

// A toy task: y = 2x + 1 by one linear unit, batches a function of (epoch, step).
class LineTask : public TrainingTask {
 public:
  LineTask() : lin_(1, 1) {}
  torch::nn::Module& Model() override { return *lin_; }
  int64_t StepsPerEpoch() const override { return 5; }
  std::pair<torch::Tensor, LossTerms> Step(int epoch, int64_t step) override {
    const torch::Tensor x = torch::linspace(-1, 1, 8).view({8, 1}) * (1 + 0.1 * epoch) + 0.01 * step;
    const torch::Tensor l = (lin_->forward(x) - (2 * x + 1)).pow(2).mean();
    return {l, {{"total", l.item<double>()}}};
  }
  LossTerms Validate() override { return {{"total", Step(0, 0).first.item<double>()}}; }
  void SaveModel(const std::string& path) override {
    torch::serialize::OutputArchive a;
    lin_->save(a);
    a.save_to(path);
  }
  torch::nn::Linear lin_;
};

TEST(A3nTrainingTest, ResumingGivesTheSameWeightsAsOneRunAndAnOldCheckpointIsNeverOverwritten) {
  const fs::path d = TempDir("resume");
  torch::manual_seed(1);
  LineTask whole;
  const double before = whole.Validate()[0].second;
  TrainOptions o;
  o.out = (d / "whole.pt").string();
  o.epochs = 4;
  o.lr = 0.05;
  o.checkpoint_every = 2;
  RunTraining(whole, o);
  EXPECT_LT(whole.Validate()[0].second, 0.5 * before);

  torch::manual_seed(1);
  LineTask first;
  TrainOptions o1 = o;
  o1.out = (d / "split.pt").string();
  o1.epochs = 2;
  RunTraining(first, o1);
  EXPECT_THROW(RunTraining(first, o1), std::invalid_argument);  // a checkpoint is there
  torch::manual_seed(99);  // other initial weights: the checkpoint must replace them
  LineTask second;
  o1.epochs = 4;
  o1.resume = true;
  RunTraining(second, o1);
  EXPECT_TRUE(torch::equal(whole.lin_->weight, second.lin_->weight));
  EXPECT_TRUE(torch::equal(whole.lin_->bias, second.lin_->bias));

  // The CSV: train rows every 2 steps and at each epoch's end, a val row after each epoch.
  std::ifstream csv(LossesCsv(o1.out));
  std::string line;
  int train = 0, val = 0;
  std::getline(csv, line);
  EXPECT_EQ(line, "epoch,step,iteration,split,total");
  while (std::getline(csv, line)) (line.find(",val,") != std::string::npos ? val : train)++;
  EXPECT_EQ(train, 4 * 3);
  EXPECT_EQ(val, 4);
  EXPECT_TRUE(fs::exists(d / "split.losses.png"));
}

TEST(A3nTrainingTest, ACosineScheduleFallsToAHundredthAndAWarmupRisesFromAHundredth) {
  TrainOptions o;
  o.lr = 1e-3;
  o.epochs = 4;
  EXPECT_DOUBLE_EQ(ScheduledLr(o, 2, 5, 10), 1e-3);  // constant by default
  o.lr_schedule = "cosine";
  EXPECT_NEAR(ScheduledLr(o, 0, 0, 10), 1e-3, 1e-12);
  EXPECT_NEAR(ScheduledLr(o, 2, 0, 10), 0.5 * (1e-3 + 1e-5), 1e-12);  // half-way
  EXPECT_NEAR(ScheduledLr(o, 3, 10, 10), 1e-5, 1e-12);                // the end
  EXPECT_GT(ScheduledLr(o, 1, 3, 10), ScheduledLr(o, 1, 4, 10));
  // A warm-up of 20 steps: a hundredth at the first step, half-way at the tenth (of the cosine
  // value there), the schedule itself from the twentieth on, in either schedule.
  o.warmup_steps = 20;
  const double at10 = 1e-3 * 0.5 * (1.0 + 1e-2) + 1e-3 * 0.5 * (1.0 - 1e-2) * std::cos(M_PI * 10 / 40);
  EXPECT_NEAR(ScheduledLr(o, 0, 0, 10), 1e-5, 1e-12);
  EXPECT_NEAR(ScheduledLr(o, 1, 0, 10), (0.01 + 0.99 * 0.5) * at10, 1e-12);
  o.warmup_steps = 0;
  const double at20 = ScheduledLr(o, 2, 0, 10);
  o.warmup_steps = 20;
  EXPECT_DOUBLE_EQ(ScheduledLr(o, 2, 0, 10), at20);
  o.lr_schedule = "constant";
  EXPECT_NEAR(ScheduledLr(o, 0, 5, 10), 1e-3 * (0.01 + 0.99 * 0.25), 1e-12);
  EXPECT_DOUBLE_EQ(ScheduledLr(o, 2, 5, 10), 1e-3);
  o.warmup_steps = 0;
  o.lr_schedule = "step";
  EXPECT_THROW(ScheduledLr(o, 0, 0, 10), std::invalid_argument);

  // The loop applies it: the rates it reports follow the schedule, and training with it still
  // lowers the loss.
  const fs::path d = TempDir("cosine");
  torch::manual_seed(1);
  LineTask task;
  const double before = task.Validate()[0].second;
  o.lr = 0.05;
  o.lr_schedule = "cosine";
  o.out = (d / "m.pt").string();
  std::vector<double> seen;
  RunTraining(task, o, [&](const TrainProgress& p) {
    EXPECT_DOUBLE_EQ(p.lr, ScheduledLr(o, p.epoch, p.step - 1, p.steps));
    seen.push_back(p.lr);
  });
  ASSERT_EQ(seen.size(), static_cast<size_t>(4 * task.StepsPerEpoch()));
  EXPECT_NEAR(seen.front(), 0.05, 1e-12);
  EXPECT_LT(seen.back(), 0.1 * 0.05);
  EXPECT_LT(task.Validate()[0].second, 0.5 * before);
}

}  // namespace
}  // namespace pomona::a3n
