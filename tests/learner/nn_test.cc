// Every layer tested four ways (tiny-dnn's discipline): forward against a hand-computed
// value, a central-difference gradient check, a save/load round trip, and a small problem
// it learns.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "learner/nn/activations.h"
#include "learner/nn/adam.h"
#include "learner/nn/categorical.h"
#include "learner/nn/checkpoint.h"
#include "learner/nn/conv2d.h"
#include "learner/nn/embedding.h"
#include "learner/nn/film.h"
#include "learner/nn/layer_norm.h"
#include "learner/nn/linear.h"
#include "learner/nn/spatial_softmax.h"
#include "tests/learner/grad_check.h"

namespace evolve::nn {
namespace {

Mat Random(int r, int c, std::mt19937_64& rng, float scale = 1.0f) {
  std::normal_distribution<float> n(0.0f, scale);
  Mat m(r, c);
  for (int i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
  return m;
}

using testing::GradError;

float Dot(const Mat& a, const Mat& b) { return (a.array() * b.array()).sum(); }

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / (name + std::to_string(::getpid()))).string();
}

// Saves and reloads `params`, returning the loaded copy.
Vec RoundTrip(const Vec& params, const std::string& arch) {
  Checkpoint c{arch, params, {}, "{}"}, back;
  std::string error;
  const std::string path = TempPath("nn_ckpt_");
  EXPECT_TRUE(SaveCheckpoint(path, c, &error)) << error;
  EXPECT_TRUE(LoadCheckpoint(path, arch, &back, &error)) << error;
  std::filesystem::remove(path);
  return back.params;
}

// ---------------------------------------------------------------------------- Linear
TEST(Linear, ForwardMatchesHandComputed) {
  ParameterLayout layout;
  Linear l(&layout, "fc", 2, 2);
  Vec p(layout.total());
  p << 1, 2, 3, 4, 0.5f, -1;  // W = [[1, 2], [3, 4]], b = [0.5, -1]
  Mat x(1, 2), y;
  x << 1, 1;
  l.Forward(p.data(), x, &y);
  EXPECT_FLOAT_EQ(y(0, 0), 3.5f);
  EXPECT_FLOAT_EQ(y(0, 1), 6.0f);
}

// Every row of ForwardAsAlone carries the bits of Forward on that row alone, for shapes
// whose input is not a whole number of SIMD packets and whose output ends inside Eigen's
// 8-row blocks and inside a kAsAloneBlock; and the batched Forward is not generally so
// (otherwise the test proves nothing about the batch-1 path being the reference).
TEST(Linear, ForwardAsAloneGivesEveryRowItsBatchOneBits) {
  std::mt19937_64 rng(11);
  int batched_differs = 0;
  for (auto [in, out] : std::vector<std::pair<int, int>>{{128, 1792}, {105, 128}, {13, 37}, {32, 64}, {7, 3}, {300, 45}}) {
    ParameterLayout layout;
    Linear l(&layout, "fc", in, out);
    Vec p(layout.total());
    l.Init(p.data(), rng);
    for (int i = 0; i < out; ++i) p[p.size() - out + i] = 0.01f * i;  // a bias, so its addition is covered
    for (int n : {1, 2, 3, 8, 33}) {
      const Mat x = Random(n, in, rng);
      Mat y, batched;
      l.ForwardAsAlone(p.data(), x, &y);
      l.Forward(p.data(), x, &batched);
      ASSERT_EQ(y.rows(), n);
      ASSERT_EQ(y.cols(), out);
      for (int r = 0; r < n; ++r) {
        Mat row = x.row(r), alone;
        l.Forward(p.data(), row, &alone);
        ASSERT_EQ(std::memcmp(y.row(r).data(), alone.data(), sizeof(float) * out), 0)
            << "in " << in << " out " << out << " batch " << n << " row " << r;
        batched_differs += std::memcmp(batched.row(r).data(), alone.data(), sizeof(float) * out) != 0;
      }
      EXPECT_LT((y - batched).cwiseAbs().maxCoeff(), 1e-4f * in);  // the same product, rounded otherwise
    }
  }
  EXPECT_GT(batched_differs, 0);
}

TEST(Linear, GradientsMatchCentralDifferences) {
  std::mt19937_64 rng(1);
  ParameterLayout layout;
  Linear l(&layout, "fc", 5, 4);
  Vec p(layout.total());
  l.Init(p.data(), rng);
  Mat x = Random(3, 5, rng), r = Random(3, 4, rng), y, dx;
  auto loss = [&] { l.Forward(p.data(), x, &y); return Dot(y, r); };
  Vec g = Vec::Zero(p.size());
  l.Backward(p.data(), x, r, &dx, g.data());
  EXPECT_LT(GradError(loss, p.data(), p.size(), g.data()), 1e-2f);
  EXPECT_LT(GradError(loss, x.data(), x.size(), dx.data()), 1e-2f);
}

TEST(Linear, SaveLoadRoundTrip) {
  std::mt19937_64 rng(2);
  ParameterLayout layout;
  Linear l(&layout, "fc", 6, 3);
  Vec p(layout.total());
  l.Init(p.data(), rng);
  const Vec q = RoundTrip(p, "linear 6 3");
  Mat x = Random(2, 6, rng), a, b;
  l.Forward(p.data(), x, &a);
  l.Forward(q.data(), x, &b);
  EXPECT_EQ(a, b);
}

TEST(Linear, LearnsALinearMap) {
  std::mt19937_64 rng(3);
  ParameterLayout layout;
  Linear l(&layout, "fc", 3, 2);
  Vec p(layout.total()), g(layout.total());
  l.Init(p.data(), rng);
  Mat A = Random(3, 2, rng);
  Adam adam(p.size(), {.lr = 0.05f, .clip_norm = 0});
  float loss = 0;
  for (int it = 0; it < 400; ++it) {
    Mat x = Random(16, 3, rng), y;
    const Mat target = x * A;
    l.Forward(p.data(), x, &y);
    const Mat d = (y - target) / 16.0f;
    loss = 0.5f * d.squaredNorm() * 16;
    g.setZero();
    l.Backward(p.data(), x, d, nullptr, g.data());
    adam.Step(&p, &g);
  }
  EXPECT_LT(loss, 1e-3f);
}

// ---------------------------------------------------------------------------- Conv2d
TEST(Conv2d, ForwardMatchesHandComputed) {
  ParameterLayout layout;
  Conv2d c(&layout, "conv", 1, 1, 3, 3, 2, 1, 0);
  Vec p(layout.total());
  p << 1, 1, 1, 1, 0.5f;
  Mat x(1, 9), y;
  x << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  c.Forward(p.data(), x, &y);
  ASSERT_EQ(y.cols(), 4);
  EXPECT_FLOAT_EQ(y(0, 0), 12.5f);
  EXPECT_FLOAT_EQ(y(0, 1), 16.5f);
  EXPECT_FLOAT_EQ(y(0, 2), 24.5f);
  EXPECT_FLOAT_EQ(y(0, 3), 28.5f);
}

TEST(Conv2d, StridePaddingShapes) {
  ParameterLayout layout;
  Conv2d c(&layout, "conv", 3, 8, 64, 64, 5, 2, 2);
  EXPECT_EQ(c.out_h(), 32);
  EXPECT_EQ(c.out_w(), 32);
  EXPECT_THROW(Conv2d(&layout, "bad", 1, 1, 2, 2, 5, 1, 0), std::invalid_argument);
}

// The im2col path (padding in runs, stride-split rows) against the convolution computed
// directly from its definition, in double, on shapes that reach every branch: stride 1,
// 2 (even and odd widths) and 3, padding wider than a kernel's reach, no padding.
TEST(Conv2d, ForwardAndInputGradientMatchTheDirectConvolutionOnEveryShape) {
  struct Shape { int cin, cout, h, w, k, stride, pad; };
  for (const Shape s : {Shape{6, 4, 12, 12, 5, 2, 2}, Shape{2, 3, 9, 11, 3, 2, 1}, Shape{3, 2, 10, 7, 3, 1, 1},
                        Shape{2, 2, 11, 10, 5, 3, 2}, Shape{1, 2, 8, 9, 4, 2, 0}, Shape{2, 1, 6, 6, 3, 1, 3}}) {
    std::mt19937_64 rng(11);
    ParameterLayout layout;
    Conv2d c(&layout, "conv", s.cin, s.cout, s.h, s.w, s.k, s.stride, s.pad);
    Vec p(layout.total());
    c.Init(p.data(), rng);
    for (int i = 0; i < s.cout; ++i) p[p.size() - s.cout + i] = 0.1f * (i + 1);  // a bias per channel
    const Mat x = Random(2, c.in_size(), rng), dy = Random(2, c.out_size(), rng);
    Mat y, dx;
    c.Forward(p.data(), x, &y);
    Vec g = Vec::Zero(p.size());
    c.Backward(p.data(), x, dy, &dx, g.data());
    const int ho = c.out_h(), wo = c.out_w();
    for (int n = 0; n < 2; ++n) {
      std::vector<double> dx_ref(c.in_size(), 0.0);
      for (int co = 0; co < s.cout; ++co)
        for (int oy = 0; oy < ho; ++oy)
          for (int ox = 0; ox < wo; ++ox) {
            double acc = p[p.size() - s.cout + co];
            for (int ci = 0; ci < s.cin; ++ci)
              for (int ky = 0; ky < s.k; ++ky)
                for (int kx = 0; kx < s.k; ++kx) {
                  const int iy = oy * s.stride - s.pad + ky, ix = ox * s.stride - s.pad + kx;
                  if (iy < 0 || iy >= s.h || ix < 0 || ix >= s.w) continue;
                  const double w = p[((co * s.cin + ci) * s.k + ky) * s.k + kx];
                  const int in = (ci * s.h + iy) * s.w + ix;
                  acc += w * x(n, in);
                  dx_ref[in] += w * dy(n, (co * ho + oy) * wo + ox);
                }
            ASSERT_NEAR(y(n, (co * ho + oy) * wo + ox), acc, 1e-4) << "shape k" << s.k << " s" << s.stride << " p" << s.pad;
          }
      for (int i = 0; i < c.in_size(); ++i) ASSERT_NEAR(dx(n, i), dx_ref[i], 1e-4) << "input " << i;
    }
  }
}

// Im2Col against the patch matrix written from its definition, value for value (the GEMM
// after it then rounds the same way whichever path made it), on the shapes that take the
// one-copy-per-tap path (every phase as wide as the output: the policy's and the critic's
// layers, stride 1 "same", stride 3) and those that do not (odd widths, no padding).
TEST(Conv2d, Im2ColIsThePatchMatrixExactlyOnEveryPath) {
  struct Shape { int cin, h, w, k, stride, pad; };
  for (const Shape s : {Shape{6, 64, 64, 5, 2, 2}, Shape{16, 32, 32, 3, 2, 1}, Shape{32, 16, 16, 3, 2, 1},
                        Shape{3, 16, 16, 5, 2, 2}, Shape{2, 9, 11, 3, 2, 1}, Shape{3, 10, 7, 3, 1, 1},
                        Shape{2, 11, 12, 5, 3, 2}, Shape{1, 8, 9, 4, 2, 0}, Shape{2, 6, 6, 3, 1, 3},
                        Shape{2, 7, 8, 3, 2, 1}, Shape{1, 12, 12, 1, 1, 0}, Shape{2, 9, 9, 4, 3, 1}}) {
    std::mt19937_64 rng(12);
    ParameterLayout layout;
    Conv2d c(&layout, "conv", s.cin, 2, s.h, s.w, s.k, s.stride, s.pad);
    const Mat x = Random(1, c.in_size(), rng);
    Mat cols;
    for (int pass = 0; pass < 2; ++pass) {  // twice: a buffer reused from the call before changes nothing
      cols.setConstant(s.cin * s.k * s.k, c.out_h() * c.out_w(), 7.0f);
      c.Im2Col(x.data(), &cols);
      ASSERT_EQ(cols.rows(), s.cin * s.k * s.k);
      ASSERT_EQ(cols.cols(), c.out_h() * c.out_w());
      for (int ci = 0; ci < s.cin; ++ci)
        for (int ky = 0; ky < s.k; ++ky)
          for (int kx = 0; kx < s.k; ++kx)
            for (int oy = 0; oy < c.out_h(); ++oy)
              for (int ox = 0; ox < c.out_w(); ++ox) {
                const int iy = oy * s.stride - s.pad + ky, ix = ox * s.stride - s.pad + kx;
                const float want = iy < 0 || iy >= s.h || ix < 0 || ix >= s.w ? 0.0f : x(0, (ci * s.h + iy) * s.w + ix);
                ASSERT_EQ(cols((ci * s.k + ky) * s.k + kx, oy * c.out_w() + ox), want)
                    << "cin " << s.cin << " " << s.h << "x" << s.w << " k" << s.k << " s" << s.stride << " p" << s.pad
                    << " tap " << ci << "," << ky << "," << kx << " pixel " << oy << "," << ox;
              }
    }
  }
}

// The direct forward against (1) each output summed from zero over its taps in (c, ky, kx)
// order, `acc += w * x` (contracted to one multiply-add where the build level has FMA, as in
// the library), bit for bit, on shapes that reach every branch: channels past a block of
// four, groups of eight columns past a run of three, output columns past a group of eight,
// strides 1 to 3, padding wider than the kernel, none; and (2) at the default level
// (x86-64-v3: AVX2 and FMA, no AVX-512), im2col + Eigen's GEMM, the path every published
// figure was made with, bit for bit on the encoder's layers (one and two views, 64 and 128
// px). Eigen's own order depends on the shape and the level (its leftover rows add even and
// odd taps apart), so (2) holds only there; elsewhere the two agree to rounding, and the
// double-precision test above checks the values. Three samples per call: the weights and
// offsets prepared once serve every sample.
TEST(Conv2d, TheDirectForwardSumsEveryOutputInTapOrder) {
  struct Shape { int cin, cout, h, w, k, stride, pad; bool encoder; };
  for (const Shape s : {Shape{6, 16, 64, 64, 5, 2, 2, true}, Shape{16, 32, 32, 32, 3, 2, 1, true},
                        Shape{32, 32, 16, 16, 3, 2, 1, true}, Shape{3, 16, 64, 64, 5, 2, 2, true},
                        Shape{6, 16, 128, 128, 5, 2, 2, true}, Shape{16, 32, 64, 64, 3, 2, 1, true},
                        Shape{32, 32, 32, 32, 3, 2, 1, true}, Shape{2, 3, 9, 11, 3, 2, 1, false},
                        Shape{3, 10, 10, 7, 3, 1, 1, false}, Shape{2, 9, 11, 12, 5, 3, 2, false},
                        Shape{1, 2, 8, 9, 4, 2, 0, false}, Shape{2, 17, 6, 6, 3, 1, 3, false},
                        Shape{4, 8, 40, 40, 3, 1, 1, false}, Shape{2, 24, 35, 37, 5, 2, 2, false}}) {
    std::mt19937_64 rng(13);
    ParameterLayout layout;
    Conv2d c(&layout, "conv", s.cin, s.cout, s.h, s.w, s.k, s.stride, s.pad);
    Vec p(layout.total());
    c.Init(p.data(), rng);
    const int taps = s.cin * s.k * s.k, ho = c.out_h(), wo = c.out_w();
    for (int i = 0; i < s.cout; ++i) p[p.size() - s.cout + i] = 0.1f * (i + 1) - 0.5f;
    Mat x = Random(3, c.in_size(), rng);
    x = x.cwiseMax(0.0f);  // as after a ReLU: exact zeros among the inputs
    Mat direct, gemm;
    c.Forward(p.data(), x, &direct);
    ASSERT_EQ(direct.cols(), c.out_size());
    int differ = 0;
    for (int n = 0; n < 3; ++n)
      for (int co = 0; co < s.cout; ++co)
        for (int oy = 0; oy < ho; ++oy)
          for (int ox = 0; ox < wo; ++ox) {
            float acc = 0.0f;
            for (int ci = 0; ci < s.cin; ++ci)
              for (int ky = 0; ky < s.k; ++ky)
                for (int kx = 0; kx < s.k; ++kx) {
                  const int iy = oy * s.stride - s.pad + ky, ix = ox * s.stride - s.pad + kx;
                  const float in = iy < 0 || iy >= s.h || ix < 0 || ix >= s.w ? 0.0f : x(n, (ci * s.h + iy) * s.w + ix);
                  acc += p[co * taps + (ci * s.k + ky) * s.k + kx] * in;
                }
            const float want = acc + p[p.size() - s.cout + co];
            differ += std::memcmp(&want, &direct(n, (co * ho + oy) * wo + ox), sizeof(float)) != 0;
          }
    EXPECT_EQ(differ, 0) << "of " << direct.size() << " outputs differ from the tap-order sum: cin " << s.cin
                         << " cout " << s.cout << " " << s.h << "x" << s.w << " k" << s.k << " s" << s.stride << " p"
                         << s.pad;
#if defined(__AVX2__) && defined(__FMA__) && !defined(__AVX512F__)  // x86-64-v3: Eigen's 8-float packets with FMA
    if (s.encoder) {
      c.ForwardByGemm(p.data(), x, &gemm);
      EXPECT_EQ(std::memcmp(direct.data(), gemm.data(), sizeof(float) * direct.size()), 0)
          << "the encoder's layer cin " << s.cin << " " << s.h << "x" << s.w << " differs from im2col + GEMM";
    }
#endif
  }
}

TEST(Conv2d, GradientsMatchCentralDifferences) {
  std::mt19937_64 rng(4);
  ParameterLayout layout;
  Conv2d c(&layout, "conv", 2, 3, 5, 6, 3, 2, 1);
  Vec p(layout.total());
  c.Init(p.data(), rng);
  Mat x = Random(2, c.in_size(), rng), r = Random(2, c.out_size(), rng), y, dx;
  auto loss = [&] { c.Forward(p.data(), x, &y); return Dot(y, r); };
  Vec g = Vec::Zero(p.size());
  c.Backward(p.data(), x, r, &dx, g.data());
  EXPECT_LT(GradError(loss, p.data(), p.size(), g.data()), 1e-2f);
  EXPECT_LT(GradError(loss, x.data(), x.size(), dx.data()), 1e-2f);
}

TEST(Conv2d, SaveLoadRoundTrip) {
  std::mt19937_64 rng(5);
  ParameterLayout layout;
  Conv2d c(&layout, "conv", 2, 4, 8, 8, 3, 1, 1);
  Vec p(layout.total());
  c.Init(p.data(), rng);
  const Vec q = RoundTrip(p, "conv");
  Mat x = Random(1, c.in_size(), rng), a, b;
  c.Forward(p.data(), x, &a);
  c.Forward(q.data(), x, &b);
  EXPECT_EQ(a, b);
}

TEST(Conv2d, LearnsATeacherFilter) {
  std::mt19937_64 rng(6);
  ParameterLayout layout;
  Conv2d student(&layout, "s", 1, 2, 6, 6, 3, 1, 1);
  ParameterLayout tl;
  Conv2d teacher(&tl, "t", 1, 2, 6, 6, 3, 1, 1);
  Vec p(layout.total()), g(layout.total()), tp(tl.total());
  student.Init(p.data(), rng);
  teacher.Init(tp.data(), rng);
  Adam adam(p.size(), {.lr = 0.02f, .clip_norm = 0});
  float first = 0, loss = 0;
  for (int it = 0; it < 300; ++it) {
    Mat x = Random(8, 36, rng), y, t;
    student.Forward(p.data(), x, &y);
    teacher.Forward(tp.data(), x, &t);
    const Mat d = (y - t) / 8.0f;
    loss = d.squaredNorm() * 8;
    if (it == 0) first = loss;
    g.setZero();
    student.Backward(p.data(), x, d, nullptr, g.data());
    adam.Step(&p, &g);
  }
  EXPECT_LT(loss, 0.01f * first);
}

// ---------------------------------------------------------------------------- LayerNorm
TEST(LayerNorm, ForwardMatchesHandComputed) {
  ParameterLayout layout;
  LayerNorm n(&layout, "ln", 3, 0.0f);
  Vec p(layout.total());
  n.Init(p.data());
  Mat x(1, 3), y;
  x << 1, 2, 3;
  n.Forward(p.data(), x, &y);
  EXPECT_NEAR(y(0, 0), -std::sqrt(1.5f), 1e-5);
  EXPECT_NEAR(y(0, 1), 0.0f, 1e-6);
  EXPECT_NEAR(y(0, 2), std::sqrt(1.5f), 1e-5);
}

TEST(LayerNorm, GradientsMatchCentralDifferences) {
  std::mt19937_64 rng(7);
  ParameterLayout layout;
  LayerNorm n(&layout, "ln", 6);
  Vec p(layout.total());
  n.Init(p.data());
  p += Vec::Random(p.size()) * 0.3f;
  Mat x = Random(3, 6, rng), r = Random(3, 6, rng), y, dx;
  auto loss = [&] { n.Forward(p.data(), x, &y); return Dot(y, r); };
  Vec g = Vec::Zero(p.size());
  n.Backward(p.data(), x, r, &dx, g.data());
  EXPECT_LT(GradError(loss, p.data(), p.size(), g.data()), 1e-2f);
  EXPECT_LT(GradError(loss, x.data(), x.size(), dx.data(), 1e-3f), 2e-2f);
}

TEST(LayerNorm, SaveLoadRoundTripAndLearnsAnAffineTarget) {
  std::mt19937_64 rng(8);
  ParameterLayout layout;
  LayerNorm n(&layout, "ln", 4);
  Vec p(layout.total()), g(layout.total());
  n.Init(p.data());
  Adam adam(p.size(), {.lr = 0.05f, .clip_norm = 0});
  const Eigen::RowVector4f scale(2, -1, 0.5f, 3), shift(1, 0, -2, 0.5f);
  float loss = 0;
  for (int it = 0; it < 400; ++it) {
    Mat x = Random(8, 4, rng), y;
    n.Forward(p.data(), x, &y);
    Mat xhat = y;  // with gamma = 1, beta = 0 this is the normalised input; target from it
    Vec unit(p.size());
    n.Init(unit.data());
    n.Forward(unit.data(), x, &xhat);
    const Mat t = (xhat.array().rowwise() * scale.array()).rowwise() + shift.array();
    const Mat d = (y - t) / 8.0f;
    loss = d.squaredNorm() * 8;
    g.setZero();
    n.Backward(p.data(), x, d, nullptr, g.data());
    adam.Step(&p, &g);
  }
  EXPECT_LT(loss, 1e-3f);
  EXPECT_EQ(RoundTrip(p, "ln"), p);
}

// ---------------------------------------------------------------------------- Embedding
TEST(Embedding, ForwardIsTheMeanOfTheTokensRows) {
  ParameterLayout layout;
  Embedding e(&layout, "emb", 3, 2);
  Vec p(layout.total());
  p << 1, 2, 3, 4, 5, 6;
  Mat y;
  e.Forward(p.data(), {{0, 2}, {1}, {}}, &y);
  EXPECT_FLOAT_EQ(y(0, 0), 3.0f);
  EXPECT_FLOAT_EQ(y(0, 1), 4.0f);
  EXPECT_FLOAT_EQ(y(1, 0), 3.0f);
  EXPECT_FLOAT_EQ(y(2, 1), 0.0f);
  EXPECT_THROW(e.Forward(p.data(), {{3}}, &y), std::out_of_range);
}

TEST(Embedding, GradientsMatchCentralDifferences) {
  std::mt19937_64 rng(9);
  ParameterLayout layout;
  Embedding e(&layout, "emb", 5, 3);
  Vec p(layout.total());
  e.Init(p.data(), rng);
  const TokenBatch tokens = {{0, 1, 1}, {4}, {2, 3}};
  Mat r = Random(3, 3, rng), y;
  auto loss = [&] { e.Forward(p.data(), tokens, &y); return Dot(y, r); };
  Vec g = Vec::Zero(p.size());
  e.Backward(tokens, r, g.data());
  EXPECT_LT(GradError(loss, p.data(), p.size(), g.data()), 1e-2f);
}

TEST(Embedding, SaveLoadRoundTripAndLearnsTargets) {
  std::mt19937_64 rng(10);
  ParameterLayout layout;
  Embedding e(&layout, "emb", 4, 2);
  Vec p(layout.total()), g(layout.total());
  e.Init(p.data(), rng);
  const TokenBatch tokens = {{0}, {1}, {2}, {3}};
  Mat target(4, 2);
  target << 1, 0, 0, 1, -1, 0, 0, -1;
  Adam adam(p.size(), {.lr = 0.05f, .clip_norm = 0});
  float loss = 0;
  for (int it = 0; it < 300; ++it) {
    Mat y;
    e.Forward(p.data(), tokens, &y);
    const Mat d = y - target;
    loss = d.squaredNorm();
    g.setZero();
    e.Backward(tokens, d, g.data());
    adam.Step(&p, &g);
  }
  EXPECT_LT(loss, 1e-3f);
  EXPECT_EQ(RoundTrip(p, "emb"), p);
}

// ---------------------------------------------------------------------------- FiLM
TEST(Film, ForwardScalesAndShiftsEachChannel) {
  Film f(2, 2);
  Mat x(1, 4), cond(1, 4), y;
  x << 1, 2, 3, 4;
  cond << 1, 0, 0.5f, -1;  // gamma = (1, 0), beta = (0.5, -1)
  f.Forward(x, cond, &y);
  EXPECT_FLOAT_EQ(y(0, 0), 2.5f);
  EXPECT_FLOAT_EQ(y(0, 1), 4.5f);
  EXPECT_FLOAT_EQ(y(0, 2), 2.0f);
  EXPECT_FLOAT_EQ(y(0, 3), 3.0f);
}

TEST(Film, GradientsMatchCentralDifferences) {
  std::mt19937_64 rng(11);
  Film f(3, 4);
  Mat x = Random(2, 12, rng), cond = Random(2, 6, rng), r = Random(2, 12, rng), y, dx, dc;
  auto loss = [&] { f.Forward(x, cond, &y); return Dot(y, r); };
  f.Backward(x, cond, r, &dx, &dc);
  EXPECT_LT(GradError(loss, x.data(), x.size(), dx.data()), 1e-2f);
  EXPECT_LT(GradError(loss, cond.data(), cond.size(), dc.data()), 1e-2f);
}

TEST(Film, ConditioningLayerLearnsPerTokenModulationAndRoundTrips) {
  // Language token -> Embedding -> Linear -> FiLM(x): learn to scale x by the token's factor.
  std::mt19937_64 rng(12);
  ParameterLayout layout;
  Embedding e(&layout, "emb", 2, 4);
  Linear l(&layout, "film", 4, 2);
  Film f(1, 3);
  Vec p(layout.total()), g(layout.total());
  e.Init(p.data(), rng);
  l.Init(p.data(), rng, 0.1f);
  Adam adam(p.size(), {.lr = 0.03f, .clip_norm = 0});
  const float factor[2] = {2.0f, -0.5f};
  float loss = 0;
  for (int it = 0; it < 500; ++it) {
    TokenBatch tokens;
    Mat x = Random(8, 3, rng), t(8, 3);
    for (int i = 0; i < 8; ++i) {
      tokens.push_back({i % 2});
      t.row(i) = x.row(i) * factor[i % 2];
    }
    Mat emb, cond, y, dx, dcond, demb;
    e.Forward(p.data(), tokens, &emb);
    l.Forward(p.data(), emb, &cond);
    f.Forward(x, cond, &y);
    const Mat d = (y - t) / 8.0f;
    loss = d.squaredNorm() * 8;
    g.setZero();
    f.Backward(x, cond, d, &dx, &dcond);
    l.Backward(p.data(), emb, dcond, &demb, g.data());
    e.Backward(tokens, demb, g.data());
    adam.Step(&p, &g);
  }
  EXPECT_LT(loss, 1e-2f);
  EXPECT_EQ(RoundTrip(p, "film"), p);
}

// ---------------------------------------------------------------------------- SpatialSoftmax
TEST(SpatialSoftmax, ForwardGivesTheExpectedCoordinates) {
  SpatialSoftmax s(1, 1, 2);
  Mat x(1, 2), y;
  x << 0, std::log(3.0f);  // p = (0.25, 0.75) at x = -1, +1
  s.Forward(x, &y);
  EXPECT_NEAR(y(0, 0), 0.5f, 1e-6);
  EXPECT_NEAR(y(0, 1), 0.0f, 1e-6);
}

TEST(SpatialSoftmax, GradientsMatchCentralDifferences) {
  std::mt19937_64 rng(13);
  SpatialSoftmax s(2, 3, 4);
  Mat x = Random(2, 24, rng), r = Random(2, 4, rng), y, dx;
  auto loss = [&] { s.Forward(x, &y); return Dot(y, r); };
  s.Backward(x, r, &dx);
  EXPECT_LT(GradError(loss, x.data(), x.size(), dx.data(), 1e-3f), 2e-2f);
}

TEST(SpatialSoftmax, ConvFeatureLearnsToPointAtTheBrightPixelAndRoundTrips) {
  // Conv -> SpatialSoftmax must report where the single lit pixel is.
  std::mt19937_64 rng(14);
  ParameterLayout layout;
  Conv2d c(&layout, "c", 1, 1, 5, 5, 3, 1, 1);
  SpatialSoftmax s(1, 5, 5);
  Vec p(layout.total()), g(layout.total());
  c.Init(p.data(), rng);
  Adam adam(p.size(), {.lr = 0.05f, .clip_norm = 0});
  std::uniform_int_distribution<int> pos(0, 24);
  float loss = 0;
  for (int it = 0; it < 600; ++it) {
    Mat x = Mat::Zero(8, 25), t(8, 2);
    for (int i = 0; i < 8; ++i) {
      const int k = pos(rng);
      x(i, k) = 1.0f;
      t(i, 0) = -1.0f + 2.0f * (k % 5) / 4;
      t(i, 1) = -1.0f + 2.0f * (k / 5) / 4;
    }
    Mat feat, y, dfeat;
    c.Forward(p.data(), x, &feat);
    s.Forward(feat, &y);
    const Mat d = (y - t) / 8.0f;
    loss = d.squaredNorm() * 8 / 8;
    g.setZero();
    s.Backward(feat, d, &dfeat);
    c.Backward(p.data(), x, dfeat, nullptr, g.data());
    adam.Step(&p, &g);
  }
  EXPECT_LT(loss, 0.02f);
  EXPECT_EQ(RoundTrip(p, "ssm"), p);
}

// ---------------------------------------------------------------------------- ReLU
TEST(Relu, ForwardAndGradient) {
  Mat x(1, 4), y, dx;
  x << -1, 2, -0.5f, 3;
  Relu::Forward(x, &y);
  EXPECT_EQ(y(0, 0), 0.0f);
  EXPECT_EQ(y(0, 1), 2.0f);
  std::mt19937_64 rng(15);
  Mat r = Random(1, 4, rng);
  Relu::Backward(y, r, &dx);
  auto loss = [&] { Relu::Forward(x, &y); return Dot(y, r); };
  EXPECT_LT(GradError(loss, x.data(), x.size(), dx.data(), 1e-3f), 1e-2f);
}

TEST(Relu, TwoLayerReluNetworkLearnsXorAndRoundTrips) {
  std::mt19937_64 rng(16);
  ParameterLayout layout;
  Linear a(&layout, "a", 2, 8), b(&layout, "b", 8, 1);
  Vec p(layout.total()), g(layout.total());
  a.Init(p.data(), rng);
  b.Init(p.data(), rng);
  Adam adam(p.size(), {.lr = 0.03f, .clip_norm = 0});
  Mat x(4, 2), t(4, 1);
  x << 0, 0, 0, 1, 1, 0, 1, 1;
  t << 0, 1, 1, 0;
  float loss = 0;
  for (int it = 0; it < 1500; ++it) {
    Mat h, hr, y, dh, dhr;
    a.Forward(p.data(), x, &h);
    Relu::Forward(h, &hr);
    b.Forward(p.data(), hr, &y);
    const Mat d = (y - t) / 4.0f;
    loss = d.squaredNorm() * 4;
    g.setZero();
    b.Backward(p.data(), hr, d, &dhr, g.data());
    Relu::Backward(hr, dhr, &dh);
    a.Backward(p.data(), x, dh, nullptr, g.data());
    adam.Step(&p, &g);
  }
  EXPECT_LT(loss, 1e-2f);
  EXPECT_EQ(RoundTrip(p, "xor"), p);
}

// ---------------------------------------------------------------------------- Categorical
TEST(Categorical, LogProbAndCrossEntropyMatchHandComputed) {
  Categorical cat(1, 2);
  Mat logits(1, 2), d;
  logits << 0, std::log(3.0f);
  const Mat lp = cat.LogProb(logits, {1});
  EXPECT_NEAR(lp(0, 0), std::log(0.75f), 1e-6);
  EXPECT_NEAR(cat.CrossEntropy(logits, {0}, &d), -std::log(0.25f), 1e-6);
  EXPECT_NEAR(d(0, 0), 0.25f - 1.0f, 1e-6);
  EXPECT_EQ(cat.Argmax(logits), std::vector<int>{1});
}

// A product of two experts by hand: one token of two bins, p = (1/4, 3/4) and (1/2, 1/2).
// The mean log-probabilities are (log(1/4) + log(1/2)) / 2 and (log(3/4) + log(1/2)) / 2,
// so the product's normalised probabilities are sqrt(1/8) and sqrt(3/8) over their sum.
TEST(Categorical, MeanLogSoftmaxIsTheProductOfExpertsByHand) {
  Categorical cat(1, 2);
  Mat a(1, 2), b(1, 2);
  a << 0, std::log(3.0f);
  b << 5, 5;  // a shift of the logits: the same distribution as (0, 0)
  const Mat m = cat.MeanLogSoftmax({&a, &b});
  EXPECT_NEAR(m(0, 0), 0.5f * (std::log(0.25f) + std::log(0.5f)), 1e-6);
  EXPECT_NEAR(m(0, 1), 0.5f * (std::log(0.75f) + std::log(0.5f)), 1e-6);
  const Mat lp = cat.LogProb(m, {1});
  const double p1 = std::sqrt(3.0 / 8) / (std::sqrt(1.0 / 8) + std::sqrt(3.0 / 8));
  EXPECT_NEAR(lp(0, 0), std::log(p1), 1e-6);
  EXPECT_EQ(cat.Argmax(m), std::vector<int>{1});
  // One member is its own log-softmax; an expert that is sure outvotes one that is not.
  EXPECT_NEAR(cat.MeanLogSoftmax({&a})(0, 1), std::log(0.75f), 1e-6);
  Mat sure(1, 2);
  sure << 10, 0;
  EXPECT_EQ(cat.Argmax(cat.MeanLogSoftmax({&a, &sure})), std::vector<int>{0});
  EXPECT_THROW(cat.MeanLogSoftmax({}), std::invalid_argument);
  Mat wide(1, 4);
  EXPECT_THROW(cat.MeanLogSoftmax({&a, &wide}), std::invalid_argument);
}

TEST(Categorical, GradientsMatchCentralDifferences) {
  std::mt19937_64 rng(17);
  Categorical cat(3, 5);
  Mat logits = Random(2, 15, rng), d;
  const std::vector<int> target = {0, 4, 2, 1, 1, 3};
  auto ce = [&] { Mat tmp; return cat.CrossEntropy(logits, target, &tmp); };
  cat.CrossEntropy(logits, target, &d);
  EXPECT_LT(GradError(ce, logits.data(), logits.size(), d.data(), 1e-3f), 1e-2f);
  Mat w = Random(2, 3, rng);
  auto wlp = [&] { return Dot(cat.LogProb(logits, target, 1.6f), w); };
  cat.LogProbGrad(logits, target, w, 1.6f, &d);
  EXPECT_LT(GradError(wlp, logits.data(), logits.size(), d.data(), 1e-3f), 1e-2f);
}

TEST(Categorical, SmoothedTargetsMatchHandComputedAndTheirGradient) {
  // Sigma 1 bin reaches 3 bins each side; at bin 0 only the right side is inside.
  Categorical cat(1, 8);
  Mat logits = Mat::Zero(1, 8), d;
  const float q[4] = {1.0f, std::exp(-0.5f), std::exp(-2.0f), std::exp(-4.5f)};
  const float mass = q[0] + q[1] + q[2] + q[3];
  EXPECT_NEAR(cat.CrossEntropy(logits, {0}, &d, 1.0f), std::log(8.0f), 1e-5) << "uniform logits: ln(8) whatever q";
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(d(0, k), 1.0f / 8 - (k < 4 ? q[k] / mass : 0.0f), 1e-6) << "bin " << k;
  logits(0, 2) = 1.0f;  // non-uniform: -sum q log p by hand
  const float lse = std::log(7.0f + std::exp(1.0f));
  float expected = 0;
  for (int k = 0; k < 4; ++k) expected += q[k] / mass * (lse - (k == 2 ? 1.0f : 0.0f));
  EXPECT_NEAR(cat.CrossEntropy(logits, {0}, &d, 1.0f), expected, 1e-5);
  // Zero smoothing is the one-hot cross-entropy exactly.
  Mat d0, d1;
  EXPECT_EQ(cat.CrossEntropy(logits, {5}, &d0, 0.0f), cat.CrossEntropy(logits, {5}, &d1));
  EXPECT_EQ(d0, d1);
  EXPECT_THROW(cat.CrossEntropy(logits, {5}, &d0, -1.0f), std::invalid_argument);
  // Gradient check with targets near both edges.
  std::mt19937_64 rng(18);
  Categorical wide(2, 16);
  Mat l = Random(2, 32, rng);
  const std::vector<int> target = {0, 15, 7, 2};
  auto ce = [&] { Mat tmp; return wide.CrossEntropy(l, target, &tmp, 2.5f); };
  wide.CrossEntropy(l, target, &d, 2.5f);
  EXPECT_LT(GradError(ce, l.data(), l.size(), d.data(), 1e-3f), 1e-2f);
}

TEST(Categorical, SamplingFollowsTheTemperature) {
  Categorical cat(1, 2);
  Mat logits(1, 2);
  logits << 0, std::log(3.0f);
  std::mt19937_64 rng(18);
  int ones = 0, ones_hot = 0;
  for (int i = 0; i < 20000; ++i) {
    ones += cat.Sample(logits, 1.0f, rng)[0];
    ones_hot += cat.Sample(logits, 100.0f, rng)[0];
  }
  EXPECT_NEAR(ones / 20000.0, 0.75, 0.015);
  EXPECT_NEAR(ones_hot / 20000.0, 0.5, 0.015);
}

// Two tokens of 10 bins, each with two nearly tied modes far apart (bins 2 and 8): a
// window of 1 around the argmax never reaches the other mode, and within it the draws follow
// softmax(l / T) renormalised over the window's bins.
TEST(Categorical, WindowSamplingStaysByTheArgmaxAndFollowsTheTemperatureThere) {
  Categorical cat(2, 10);
  Mat logits = Mat::Constant(1, 20, -5.0f);
  const float l1 = std::log(0.5f), l3 = std::log(0.25f);
  logits(0, 1) = l1, logits(0, 2) = 0, logits(0, 3) = l3, logits(0, 8) = -0.01f;  // token 0: argmax 2
  logits(0, 10 + 7) = -0.01f, logits(0, 10 + 8) = 0, logits(0, 10 + 9) = l1;      // token 1: argmax 8, at the edge
  std::mt19937_64 rng(31);
  std::vector<int> count(20, 0);
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const std::vector<int> t = cat.SampleWindow(logits, 1.0f, 1, rng);
    ASSERT_GE(t[0], 1);
    ASSERT_LE(t[0], 3);
    ASSERT_GE(t[1], 7);  // bin 9 is the last one: the window is 7..9
    ++count[t[0]], ++count[10 + t[1]];
  }
  // Token 0: weights 0.5, 1, 0.25 over bins 1..3.
  EXPECT_NEAR(count[1] / double(n), 0.5 / 1.75, 0.015);
  EXPECT_NEAR(count[2] / double(n), 1.0 / 1.75, 0.015);
  EXPECT_NEAR(count[3] / double(n), 0.25 / 1.75, 0.015);
  // Token 1 at T 0.5: weights exp(-0.02), 1, 0.25 over bins 7..9.
  std::fill(count.begin(), count.end(), 0);
  for (int i = 0; i < n; ++i) ++count[10 + cat.SampleWindow(logits, 0.5f, 1, rng)[1]];
  const double z = std::exp(-0.02) + 1 + 0.25;
  EXPECT_NEAR(count[17] / double(n), std::exp(-0.02) / z, 0.015);
  EXPECT_NEAR(count[19] / double(n), 0.25 / z, 0.015);
  // A window as wide as the bins is Sample's distribution again (the far mode included).
  int far = 0;
  for (int i = 0; i < n; ++i) far += cat.SampleWindow(logits, 1.0f, 10, rng)[0] == 8;
  const double zall = 1 + 0.5 + 0.25 + std::exp(-0.01) + 6 * std::exp(-5.0);
  EXPECT_NEAR(far / double(n), std::exp(-0.01) / zall, 0.015);
  EXPECT_THROW(cat.SampleWindow(logits, 1.0f, 0, rng), std::invalid_argument);
  EXPECT_THROW(cat.SampleWindow(logits, 0.0f, 1, rng), std::invalid_argument);
  EXPECT_THROW(cat.SampleWindow(Mat::Zero(1, 19), 1.0f, 1, rng), std::invalid_argument);
}

TEST(Categorical, LinearClassifierLearnsAndRoundTrips) {
  std::mt19937_64 rng(19);
  ParameterLayout layout;
  Linear l(&layout, "cls", 2, 3);
  Categorical cat(1, 3);
  Vec p(layout.total()), g(layout.total());
  l.Init(p.data(), rng);
  Adam adam(p.size(), {.lr = 0.05f, .clip_norm = 0});
  float loss = 0;
  for (int it = 0; it < 400; ++it) {
    Mat x = Random(16, 2, rng), logits, d;
    std::vector<int> t(16);
    for (int i = 0; i < 16; ++i) t[i] = x(i, 0) > 0.5f ? 2 : (x(i, 0) < -0.5f ? 0 : 1);
    x.col(0) *= 4.0f;  // make classes separable
    l.Forward(p.data(), x, &logits);
    loss = cat.CrossEntropy(logits, t, &d);
    g.setZero();
    l.Backward(p.data(), x, d, nullptr, g.data());
    adam.Step(&p, &g);
  }
  EXPECT_LT(loss, 0.25f);
  EXPECT_EQ(RoundTrip(p, "cls"), p);
}

// ---------------------------------------------------------------------------- Adam, checkpoint
// A wrong shape is the caller's error: every layer throws naming the call, the argument and
// both shapes, on forward and on backward, instead of reading past a buffer.
TEST(ShapeChecks, EveryLayerRefusesAWrongShapeWithTheActualShapes) {
  ParameterLayout layout;
  Linear fc(&layout, "fc", 4, 3);
  Conv2d conv(&layout, "conv", 2, 3, 5, 5, 3, 1, 1);
  LayerNorm norm(&layout, "norm", 6);
  Embedding emb(&layout, "emb", 10, 4);
  Film film(3, 25);
  SpatialSoftmax ssm(3, 5, 5);
  Categorical cat(2, 4);
  std::vector<float> p(layout.total(), 0.1f), g(layout.total(), 0.0f);
  Mat y, dx, dc;
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  const Mat x5(2, 5), dy4(2, 4);
  EXPECT_EQ(message([&] { fc.Forward(p.data(), x5, &y); }), "Linear::Forward: x has shape (2 x 5), expected (n x 4)");
  EXPECT_EQ(message([&] { fc.Backward(p.data(), Mat(2, 4), dy4, &dx, g.data()); }),
            "Linear::Backward: dy has shape (2 x 4), expected (2 x 3)");
  EXPECT_NE(message([&] { conv.Forward(p.data(), Mat(2, 49), &y); }).find("Conv2d::Forward: x has shape (2 x 49), expected (n x 50)"),
            std::string::npos);
  EXPECT_NE(message([&] { conv.Backward(p.data(), Mat(2, 50), Mat(1, 75), &dx, g.data()); }).find("(1 x 75), expected (2 x 75)"),
            std::string::npos);
  EXPECT_NE(message([&] { norm.Forward(p.data(), Mat(1, 7), &y); }).find("LayerNorm::Forward"), std::string::npos);
  EXPECT_NE(message([&] { norm.Backward(p.data(), Mat(1, 6), Mat(1, 5), &dx, g.data()); }).find("LayerNorm::Backward: dy"),
            std::string::npos);
  EXPECT_NE(message([&] { emb.Backward({{1}, {2}}, Mat(3, 4), g.data()); }).find("Embedding::Backward: dy has shape (3 x 4)"),
            std::string::npos);
  EXPECT_NE(message([&] { film.Forward(Mat(2, 75), Mat(2, 5), &y); }).find("Film::Forward: cond has shape (2 x 5), expected (2 x 6)"),
            std::string::npos);
  EXPECT_NE(message([&] { film.Backward(Mat(2, 75), Mat(2, 6), Mat(2, 74), &dx, &dc); }).find("Film::Backward: dy"),
            std::string::npos);
  EXPECT_NE(message([&] { ssm.Forward(Mat(1, 74), &y); }).find("SpatialSoftmax::Forward"), std::string::npos);
  EXPECT_NE(message([&] { ssm.Backward(Mat(1, 75), Mat(1, 5), &dx); }).find("SpatialSoftmax::Backward: dy"), std::string::npos);
  EXPECT_NE(message([&] { cat.LogProb(Mat(1, 7), {0, 0}); }).find("Categorical::LogProb: logits"), std::string::npos);
  EXPECT_NE(message([&] { cat.LogProb(Mat::Zero(1, 8), {0}); }).find("choice.size()"), std::string::npos);
  EXPECT_NE(message([&] { cat.Argmax(Mat(1, 9)); }).find("Categorical::Argmax"), std::string::npos);
  // The right shapes still pass.
  EXPECT_EQ(message([&] { fc.Forward(p.data(), Mat::Zero(2, 4), &y); }), "no throw");
  EXPECT_EQ(message([&] { conv.Forward(p.data(), Mat::Zero(2, 50), &y); }), "no throw");
}

TEST(Adam, ClipsTheGlobalNormAndRoundTripsItsState) {
  Adam adam(3, {.lr = 0.1f, .clip_norm = 1.0f});
  Vec p = Vec::Zero(3), g(3);
  g << 30, 40, 0;
  EXPECT_FLOAT_EQ(adam.Step(&p, &g), 50.0f);
  EXPECT_NEAR(g.norm(), 1.0f, 1e-5);
  Adam other(3, {});
  other.SetState(adam.State());
  EXPECT_EQ(other.State(), adam.State());
  EXPECT_EQ(other.steps(), 1);
}

// With a constant gradient Adam's bias-corrected step is lr per parameter (m̂ / sqrt(v̂) =
// 1, eps aside); the warm-up scales step t of the first W by t / W, and a restored
// optimizer goes on from its step count.
TEST(Adam, WarmUpRisesLinearlyAndResumesFromItsState) {
  const float lr = 0.01f;
  const int warmup = 4;
  Adam adam(1, {.lr = lr, .eps = 0, .clip_norm = 0, .warmup_steps = warmup});
  Vec p = Vec::Zero(1), g(1);
  std::vector<float> moves;
  for (int t = 1; t <= 6; ++t) {
    const float before = p[0];
    g << 2.0f;
    adam.Step(&p, &g);
    moves.push_back(before - p[0]);
    if (t == 2) {  // a copy restored from the state after two steps takes the same third step
      Adam restored(1, {.lr = lr, .eps = 0, .clip_norm = 0, .warmup_steps = warmup});
      restored.SetState(adam.State());
      Vec q = p, h(1);
      h << 2.0f;
      restored.Step(&q, &h);
      EXPECT_NEAR(p[0] - q[0], lr * 3 / warmup, 1e-7f);
    }
  }
  for (int t = 1; t <= 6; ++t) EXPECT_NEAR(moves[t - 1], lr * std::min(t, warmup) / warmup, 1e-7f) << "step " << t;
  Adam plain(1, {.lr = lr, .eps = 0, .clip_norm = 0});
  Vec r = Vec::Zero(1);
  g << 2.0f;
  plain.Step(&r, &g);
  EXPECT_NEAR(-r[0], lr, 1e-7f);
  EXPECT_THROW(Adam(1, {.warmup_steps = -1}), std::invalid_argument);
}

class CheckpointErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = TempPath("ckpt_err_");
    Checkpoint c{"arch/v1", Vec::LinSpaced(100, 0, 1), {Vec::Ones(7)}, R"({"iteration":3})"};
    ASSERT_TRUE(SaveCheckpoint(path_, c, &error_)) << error_;
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string path_, error_;
};

TEST_F(CheckpointErrors, RoundTripKeepsEverySection) {
  Checkpoint c;
  ASSERT_TRUE(LoadCheckpoint(path_, "arch/v1", &c, &error_)) << error_;
  EXPECT_EQ(c.params, Vec::LinSpaced(100, 0, 1));
  ASSERT_EQ(c.extra.size(), 1u);
  EXPECT_EQ(c.extra[0], Vec::Ones(7));
  EXPECT_EQ(c.metadata, R"({"iteration":3})");
}

TEST_F(CheckpointErrors, TruncatedFileIsAClearError) {
  std::filesystem::resize_file(path_, std::filesystem::file_size(path_) - 10);
  Checkpoint c;
  EXPECT_FALSE(LoadCheckpoint(path_, "", &c, &error_));
  EXPECT_NE(error_.find("truncated"), std::string::npos) << error_;
}

TEST_F(CheckpointErrors, AlteredByteFailsTheChecksum) {
  std::fstream f(path_, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(-20, std::ios::end);
  f.put('\x7f');
  f.close();
  Checkpoint c;
  EXPECT_FALSE(LoadCheckpoint(path_, "", &c, &error_));
  EXPECT_NE(error_.find("checksum"), std::string::npos) << error_;
}

TEST_F(CheckpointErrors, ArchitectureMismatchNamesBoth) {
  Checkpoint c;
  EXPECT_FALSE(LoadCheckpoint(path_, "arch/v2", &c, &error_));
  EXPECT_NE(error_.find("arch/v1"), std::string::npos);
  EXPECT_NE(error_.find("arch/v2"), std::string::npos);
}

TEST_F(CheckpointErrors, ForeignOrMissingFile) {
  Checkpoint c;
  EXPECT_FALSE(LoadCheckpoint(path_ + ".none", "", &c, &error_));
  EXPECT_NE(error_.find("cannot open"), std::string::npos);
  std::ofstream(path_) << "hello world, not a checkpoint";
  EXPECT_FALSE(LoadCheckpoint(path_, "", &c, &error_));
  EXPECT_NE(error_.find("bad magic"), std::string::npos);
}

}  // namespace
}  // namespace evolve::nn
