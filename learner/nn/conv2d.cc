#include "learner/nn/conv2d.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "learner/nn/check.h"

namespace evolve::nn {

Conv2d::Conv2d(ParameterLayout* layout, const std::string& name, int cin, int cout, int h, int w, int k,
               int stride, int pad)
    : cin_(cin), cout_(cout), h_(h), w_(w), k_(k), stride_(stride), pad_(pad) {
  ho_ = (h + 2 * pad - k) / stride + 1;
  wo_ = (w + 2 * pad - k) / stride + 1;
  if (ho_ <= 0 || wo_ <= 0) {
    throw std::invalid_argument(name + ": kernel " + std::to_string(k) + " does not fit a " + std::to_string(h) +
                                "x" + std::to_string(w) + " input");
  }
  w_off_ = layout->Add(name + ".weight", cout * cin * k * k);
  b_off_ = layout->Add(name + ".bias", cout);
}

void Conv2d::Init(float* params, std::mt19937_64& rng) const {
  const float bound = std::sqrt(6.0f / (cin_ * k_ * k_));
  std::uniform_real_distribution<float> u(-bound, bound);
  for (int i = 0; i < cout_ * cin_ * k_ * k_; ++i) params[w_off_ + i] = u(rng);
  for (int i = 0; i < cout_; ++i) params[b_off_ + i] = 0.0f;
}

// The output columns ox whose input column ox * stride - pad + kx lies inside [0, w):
// [*lo, *hi). Outside it the patch reads the zero padding.
void Conv2d::ValidColumns(int kx, int* lo, int* hi) const {
  const int shift = kx - pad_;  // input column of output column 0
  *lo = shift >= 0 ? 0 : (-shift + stride_ - 1) / stride_;
  const int last = w_ - 1 - shift;  // ox * stride <= last
  *hi = last < 0 ? 0 : std::min(wo_, last / stride_ + 1);
  *lo = std::min(*lo, *hi);
}

// The input split by row and column phase: plane (py, px) holds x[c][s j + py][s i + px] at
// [c][j][i], hp x wp per channel, hp = ceil(h / s), wp = ceil(w / s). When wp == wo, a tap
// (ky, kx) reads, for output pixel q = oy wo + ox, plane element c hp wp + (oy + dy) wp +
// (ox + dx) (dy, dx the tap's offset in phase rows and columns): that is q plus a constant,
// so the tap's whole row of cols is one contiguous copy, then zeros written over the
// padding's rows and columns. The planes sit inside a margin so that the copy's reads at the
// padded columns stay inside the buffer (those values are overwritten). Same values as the
// row-by-row path (tests compare them exactly), about a tenth of its loop iterations.
bool Conv2d::Im2ColByPlanes(const float* x, Mat* cols) const {
  const int s = stride_, hp = (h_ + s - 1) / s, wp = (w_ + s - 1) / s;
  if (wp != wo_) return false;
  const size_t plane = static_cast<size_t>(cin_) * hp * wp, margin = static_cast<size_t>(wp) + k_ + 8;
  thread_local std::vector<float> buf;  // reused: no allocation per frame
  const size_t need = static_cast<size_t>(s) * s * plane + 2 * margin;
  // Grown, never shrunk (the layers of a network share it). Plane positions past h or w are
  // not written: the copies below read them only where zeros are then written over them.
  if (buf.size() < need) buf.resize(need);
  float* planes = buf.data() + margin;
  for (int c = 0; c < cin_; ++c)
    for (int r = 0; r < h_; ++r) {
      const float* in = x + (static_cast<size_t>(c) * h_ + r) * w_;
      float* row = planes + static_cast<size_t>(r % s) * s * plane + (static_cast<size_t>(c) * hp + r / s) * wp;
      if (s == 1) {
        std::copy(in, in + w_, row);
      } else if (s == 2 && w_ % 2 == 0) {  // both phases in one pass (vectorises as a de-interleave)
        float* odd = row + plane;
        for (int j = 0; j < w_ / 2; ++j) {
          row[j] = in[2 * j];
          odd[j] = in[2 * j + 1];
        }
      } else {
        for (int i = 0; i < w_; ++i) row[static_cast<size_t>(i % s) * plane + i / s] = in[i];
      }
    }
  cols->resize(cin_ * k_ * k_, ho_ * wo_);
  const int n = ho_ * wo_;
  auto floor_div = [](int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); };
  for (int ky = 0; ky < k_; ++ky) {
    const int t = ky - pad_, dy = floor_div(t, s), py = t - dy * s;  // iy = s oy + t = s (oy + dy) + py
    int oy_lo = 0, oy_hi = ho_;  // output rows whose input row is inside [0, h)
    while (oy_lo < ho_ && oy_lo * s + t < 0) ++oy_lo;
    while (oy_hi > oy_lo && (oy_hi - 1) * s + t >= h_) --oy_hi;
    for (int kx = 0; kx < k_; ++kx) {
      const int u = kx - pad_, dx = floor_div(u, s), px = u - dx * s;
      int lo, hi;
      ValidColumns(kx, &lo, &hi);
      const float* phase = planes + (static_cast<size_t>(py) * s + px) * plane;
      for (int c = 0; c < cin_; ++c) {
        float* row = cols->data() + static_cast<size_t>((c * k_ + ky) * k_ + kx) * n;
        const float* src = phase + static_cast<size_t>(c) * hp * wp + static_cast<ptrdiff_t>(dy) * wp + dx;
        const int a = oy_lo * wo_, b = oy_hi * wo_;  // 0 <= a <= b <= n
        std::fill(row, row + a, 0.0f);
        if (b > a) std::memcpy(row + a, src + a, sizeof(float) * static_cast<size_t>(b - a));
        std::fill(row + b, row + n, 0.0f);
        if (lo > 0 || hi < wo_) {
          for (int oy = oy_lo; oy < oy_hi; ++oy) {
            float* out = row + oy * wo_;
            for (int ox = 0; ox < lo; ++ox) out[ox] = 0.0f;
            for (int ox = hi; ox < wo_; ++ox) out[ox] = 0.0f;
          }
        }
      }
    }
  }
  return true;
}

// Otherwise row by row: the padding's zeros written in runs and the inside copied without
// a bounds test per element (the same values as the naive loop, so the GEMM's result is
// unchanged to the bit). For stride > 1 the input is first split by column phase (column j * stride
// + p of a row goes to position j of phase p), so every patch row is a contiguous copy.
// The naive loop spent about 70% of the first convolution's time here.
void Conv2d::Im2Col(const float* x, Mat* cols) const {
  if (Im2ColByPlanes(x, cols)) return;
  cols->resize(cin_ * k_ * k_, ho_ * wo_);
  const int phase_w = (w_ + stride_ - 1) / stride_;
  thread_local std::vector<float> split;  // reused: no allocation or zeroing per frame
  if (stride_ > 1) {
    split.resize(static_cast<size_t>(stride_) * cin_ * h_ * phase_w);
    const size_t plane = static_cast<size_t>(cin_) * h_ * phase_w;  // one phase
    for (int r = 0; r < cin_ * h_; ++r) {
      const float* in = x + r * w_;
      float* out = split.data() + static_cast<size_t>(r) * phase_w;
      if (stride_ == 2 && w_ % 2 == 0) {  // both phases in one pass (vectorises as a de-interleave)
        float* odd = out + plane;
        for (int j = 0; j < w_ / 2; ++j) {
          out[j] = in[2 * j];
          odd[j] = in[2 * j + 1];
        }
        continue;
      }
      for (int p = 0; p < stride_; ++p) {
        const int n = (w_ - p + stride_ - 1) / stride_;  // columns of phase p
        for (int j = 0; j < n; ++j) out[p * plane + j] = in[j * stride_ + p];
      }
    }
  }
  for (int c = 0; c < cin_; ++c)
    for (int ky = 0; ky < k_; ++ky)
      for (int kx = 0; kx < k_; ++kx) {
        float* row = cols->data() + ((c * k_ + ky) * k_ + kx) * ho_ * wo_;
        int lo, hi;
        ValidColumns(kx, &lo, &hi);
        const int shift = kx - pad_;  // input column of output column ox: ox * stride + shift
        const int phase = ((shift % stride_) + stride_) % stride_, base = (shift - phase) / stride_;
        for (int oy = 0; oy < ho_; ++oy) {
          float* out = row + oy * wo_;
          const int iy = oy * stride_ - pad_ + ky;
          if (iy < 0 || iy >= h_) {
            std::fill(out, out + wo_, 0.0f);
            continue;
          }
          // in[ox] is the input under output column ox
          const float* in = stride_ == 1 ? x + (c * h_ + iy) * w_ + shift
                                         : split.data() + (static_cast<size_t>(phase) * cin_ * h_ + c * h_ + iy) * phase_w + base;
          for (int ox = 0; ox < lo; ++ox) out[ox] = 0.0f;  // a few columns of padding at most
          // Eigen's packets inline: a call to memmove per row of 32 floats cost more than the copy.
          VecMap(out + lo, hi - lo) = ConstVecMap(in + lo, hi - lo);
          for (int ox = hi; ox < wo_; ++ox) out[ox] = 0.0f;
        }
      }
}

// The adjoint of Im2Col, in the same element order as the naive loop (so sums round alike).
void Conv2d::Col2ImAdd(const Mat& cols, float* dx) const {
  for (int c = 0; c < cin_; ++c)
    for (int ky = 0; ky < k_; ++ky)
      for (int kx = 0; kx < k_; ++kx) {
        const float* row = cols.data() + ((c * k_ + ky) * k_ + kx) * ho_ * wo_;
        int lo, hi;
        ValidColumns(kx, &lo, &hi);
        const int shift = kx - pad_;
        for (int oy = 0; oy < ho_; ++oy) {
          const int iy = oy * stride_ - pad_ + ky;
          if (iy < 0 || iy >= h_) continue;
          const float* in = row + oy * wo_;
          float* out = dx + (c * h_ + iy) * w_ + shift;
          for (int ox = lo; ox < hi; ++ox) out[ox * stride_] += in[ox];
        }
      }
}

namespace {
// Eight floats: GCC's vector extension, so one source serves every -march level (split into
// two SSE registers at the x86-64 baseline). With -ffp-contract=fast (the network library's
// flag) `acc += w * v` is one fused multiply-add where the CPU level has FMA, and a multiply
// then an add where it does not: what Eigen's GEMM kernel does at that level.
typedef float V8 __attribute__((vector_size(32)));
inline V8 Load8(const float* p) {
  V8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store8(float* p, V8 v) { std::memcpy(p, &v, sizeof v); }

// G groups of eight output columns by C channels: output channel c0 + j of group g, at
// dst[g] + (c0 + j) n, is bias[j] plus the sum over taps t of w[t C + j] times the input at
// src[g] + offset[t], from zero in tap order. G C accumulators (3 x 4 = 12 of AVX2's 16
// registers) so that the multiply-adds' latency is covered and each load serves C of them.
template <int G, int C>
inline void Tile(const float* const* src, const int* offset, int taps, const float* w, const float* bias, int n,
                 float* const* dst, int c0) {
  V8 acc[G][C] = {};
  for (int t = 0; t < taps; ++t) {
    V8 v[G];
    for (int g = 0; g < G; ++g) v[g] = Load8(src[g] + offset[t]);
    for (int j = 0; j < C; ++j) {
      const float wj = w[t * C + j];
      for (int g = 0; g < G; ++g) acc[g][j] += wj * v[g];
    }
  }
  for (int g = 0; g < G; ++g)
    for (int j = 0; j < C; ++j) Store8(dst[g] + static_cast<size_t>(c0 + j) * n, acc[g][j] + bias[j]);
}
}  // namespace

// Each sample is copied into a zero-padded buffer split by column phase: padded row R (0 <=
// R < h + 2 pad) and padded column X of channel c sit at ((c (h + 2 pad) + R) s + X % s) wq +
// X / s, wq = ceil((w + 2 pad) / s), so output column ox of tap kx reads position ox + kx / s
// of phase kx % s (at most wo - 1 + (k - 1) / s < wq): eight consecutive output columns are
// one unaligned load. The weights are regrouped once per call as [block of four
// channels][tap][4], so a block's four weights of a tap are adjacent; the taps' offsets and
// the groups of eight output columns are also computed once per call, for every sample.
// Each output starts from zero and adds its taps in (c, ky, kx) order, one multiply-add each
// (padding included, as zeros): the patch-matrix GEMM's order, then the bias, as
// ForwardByGemm adds it.
void Conv2d::Forward(const float* params, const Mat& x, Mat* y) const {
  CheckShape("Conv2d::Forward", "x", x, -1, in_size());
  y->resize(x.rows(), out_size());
  const float* weights = params + w_off_;
  const float* bias = params + b_off_;
  const int s = stride_, hp = h_ + 2 * pad_, wq = (w_ + 2 * pad_ + s - 1) / s;
  const int taps = cin_ * k_ * k_, n = ho_ * wo_;
  // Channels past the last block of four are read in place (a block of one).
  const int blocks = cout_ / 4;
  thread_local std::vector<float> buf, wpack;
  wpack.resize(static_cast<size_t>(blocks) * taps * 4);
  for (int b = 0; b < blocks; ++b)
    for (int t = 0; t < taps; ++t)
      for (int j = 0; j < 4; ++j) wpack[(static_cast<size_t>(b) * taps + t) * 4 + j] = weights[(b * 4 + j) * taps + t];
  // Per tap, the offset of its input for output pixel (0, 0): then (oy, ox) reads offset +
  // oy s s wq + ox.
  thread_local std::vector<int> offset;
  offset.resize(taps);
  for (int c = 0; c < cin_; ++c)
    for (int ky = 0; ky < k_; ++ky)
      for (int kx = 0; kx < k_; ++kx)
        offset[(c * k_ + ky) * k_ + kx] = ((c * hp + ky) * s + kx % s) * wq + kx / s;
  const int row_step = s * s * wq, full = wo_ / 8 * 8;
  // Every group of eight output columns of a row, as (input offset, output offset).
  thread_local std::vector<std::pair<int, int>> groups;
  groups.clear();
  for (int oy = 0; oy < ho_; ++oy)
    for (int ox = 0; ox < full; ox += 8) groups.emplace_back(oy * row_step + ox, oy * wo_ + ox);
  const int ng = static_cast<int>(groups.size());
  const size_t need = static_cast<size_t>(cin_) * hp * s * wq;
  if (buf.size() < need) buf.resize(need);
  const float* in = buf.data();
  for (int i = 0; i < x.rows(); ++i) {
    const float* xi = x.data() + i * x.cols();
    float* yi = y->data() + i * y->cols();
    // Zeroed every time: the buffer is shared by every layer of this thread.
    std::fill(buf.begin(), buf.begin() + need, 0.0f);
    for (int c = 0; c < cin_; ++c)
      for (int r = 0; r < h_; ++r) {
        const float* src = xi + (static_cast<size_t>(c) * h_ + r) * w_;
        float* row = buf.data() + (static_cast<size_t>(c) * hp + r + pad_) * s * wq;
        // input column i is padded column X = i + pad: phase X % s, position X / s
        if (s == 2) {  // both phases in one pass (vectorises as a de-interleave)
          float* even = row + static_cast<size_t>(pad_ % 2) * wq + pad_ / 2;        // columns 0, 2, 4, ...
          float* odd = row + static_cast<size_t>((pad_ + 1) % 2) * wq + (pad_ + 1) / 2;  // 1, 3, 5, ...
          for (int j = 0; j < w_ / 2; ++j) {
            even[j] = src[2 * j];
            odd[j] = src[2 * j + 1];
          }
          if (w_ % 2) even[w_ / 2] = src[w_ - 1];
          continue;
        }
        for (int p = 0; p < s; ++p) {
          const int i0 = ((p - pad_) % s + s) % s;  // the first input column of phase p
          float* out = row + static_cast<size_t>(p) * wq + (i0 + pad_) / s;
          if (s == 1) {
            std::memcpy(out, src, sizeof(float) * w_);
          } else {
            for (int c0 = i0, j = 0; c0 < w_; c0 += s, ++j) out[j] = src[c0];
          }
        }
      }
    auto run = [&](auto g_count, int g0) {
      constexpr int G = decltype(g_count)::value;
      const float* from[G];
      float* to[G];
      for (int g = 0; g < G; ++g) from[g] = in + groups[g0 + g].first, to[g] = yi + groups[g0 + g].second;
      for (int b = 0; b < blocks; ++b)
        Tile<G, 4>(from, offset.data(), taps, wpack.data() + static_cast<size_t>(b) * taps * 4, bias + 4 * b, n, to,
                   4 * b);
      for (int co = blocks * 4; co < cout_; ++co)
        Tile<G, 1>(from, offset.data(), taps, weights + static_cast<size_t>(co) * taps, bias + co, n, to, co);
    };
    int g0 = 0;
    for (; g0 + 3 <= ng; g0 += 3) run(std::integral_constant<int, 3>(), g0);
    for (; g0 < ng; ++g0) run(std::integral_constant<int, 1>(), g0);
    if (full < wo_) {  // the columns past the last group of eight, as one group padded with zeros
      const int rest = wo_ - full;
      for (int oy = 0; oy < ho_; ++oy) {
        const float* base = in + static_cast<size_t>(oy) * row_step + full;
        for (int co = 0; co < cout_; ++co) {
          V8 acc = {};
          for (int t = 0; t < taps; ++t) {
            V8 v = {};
            std::memcpy(&v, base + offset[t], sizeof(float) * rest);
            acc += weights[co * taps + t] * v;
          }
          acc += bias[co];
          std::memcpy(yi + static_cast<size_t>(co) * n + oy * wo_ + full, &acc, sizeof(float) * rest);
        }
      }
    }
  }
}

void Conv2d::ForwardByGemm(const float* params, const Mat& x, Mat* y) const {
  CheckShape("Conv2d::ForwardByGemm", "x", x, -1, in_size());
  ConstMatMap W(params + w_off_, cout_, cin_ * k_ * k_);
  ConstVecMap b(params + b_off_, cout_);
  y->resize(x.rows(), out_size());
  thread_local Mat cols;  // reused across calls: a fresh 600 kB per frame cost page faults
  for (int i = 0; i < x.rows(); ++i) {
    Im2Col(x.data() + i * x.cols(), &cols);
    MatMap out(y->data() + i * y->cols(), cout_, ho_ * wo_);
    out.noalias() = W * cols;
    for (int r = 0; r < cout_; ++r) out.row(r).array() += b[r];  // contiguous rows: vectorised
  }
}

void Conv2d::Backward(const float* params, const Mat& x, const Mat& dy, Mat* dx, float* grads) const {
  CheckShape("Conv2d::Backward", "x", x, -1, in_size());
  CheckShape("Conv2d::Backward", "dy", dy, x.rows(), out_size());
  ConstMatMap W(params + w_off_, cout_, cin_ * k_ * k_);
  MatMap dW(grads + w_off_, cout_, cin_ * k_ * k_);
  VecMap db(grads + b_off_, cout_);
  if (dx) dx->setZero(x.rows(), in_size());
  Mat cols, dcols;
  for (int i = 0; i < x.rows(); ++i) {
    ConstMatMap g(dy.data() + i * dy.cols(), cout_, ho_ * wo_);
    Im2Col(x.data() + i * x.cols(), &cols);
    dW.noalias() += g * cols.transpose();
    db += g.rowwise().sum();
    if (dx) {
      dcols.noalias() = W.transpose() * g;
      Col2ImAdd(dcols, dx->data() + i * dx->cols());
    }
  }
}

}  // namespace evolve::nn
