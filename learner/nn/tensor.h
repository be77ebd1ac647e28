#pragma once
/// @file
/// Tensor conventions of the network library. A batch is a row-major float matrix with one
/// sample per row; image feature maps are stored per row in CHW order (channel-major), so a
/// (C, H, W) map of sample i is row i with C*H*W columns. Parameters of a whole network
/// live in one flat float vector (ParameterLayout hands out offsets); layers read views of
/// it and accumulate into a caller-supplied gradient buffer of the same length, as Drake's
/// MultilayerPerceptron does. Layers hold only shapes and offsets: they are immutable after
/// construction and safe to share across threads, each thread using its own activations.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace evolve::nn {

using Mat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vec = Eigen::VectorXf;
using MatMap = Eigen::Map<Mat>;
using ConstMatMap = Eigen::Map<const Mat>;
using VecMap = Eigen::Map<Vec>;
using ConstVecMap = Eigen::Map<const Vec>;
/// A view of floats aligned as a Vec's own (EIGEN_MAX_ALIGN_BYTES; so is a piece of one that
/// starts at a multiple of 16 floats): Eigen evaluates it as it does a Vec.
using AlignedVecMap = Eigen::Map<Vec, Eigen::AlignedMax>;

/// Hands out consecutive ranges of the flat parameter vector.
class ParameterLayout {
 public:
  /// Reserves `size` floats under `name`; returns the offset.
  int Add(const std::string& name, int size) {
    names_.push_back(name);
    offsets_.push_back(total_);
    total_ += size;
    return offsets_.back();
  }
  int total() const { return total_; }
  const std::vector<std::string>& names() const { return names_; }

 private:
  int total_ = 0;
  std::vector<std::string> names_;
  std::vector<int> offsets_;
};

}  // namespace evolve::nn
