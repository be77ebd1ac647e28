#include "learner/weights_payload.h"

#include <cmath>
#include <cstring>

namespace evolve {
namespace {
constexpr char kMagic[4] = {'E', 'V', 'W', '1'};
}

std::vector<uint8_t> EncodeWeights(const std::string& architecture, const nn::Vec& params) {
  const uint32_t n = static_cast<uint32_t>(architecture.size());
  std::vector<uint8_t> out(4 + 4 + n + params.size() * sizeof(float));
  std::memcpy(out.data(), kMagic, 4);
  std::memcpy(out.data() + 4, &n, 4);
  if (n) std::memcpy(out.data() + 8, architecture.data(), n);
  if (params.size()) std::memcpy(out.data() + 8 + n, params.data(), params.size() * sizeof(float));
  return out;
}

bool DecodeWeights(const std::vector<uint8_t>& b, std::string* architecture, nn::Vec* params, std::string* error) {
  if (b.size() < 8 || std::memcmp(b.data(), kMagic, 4) != 0) {
    *error = "weights payload: bad magic or shorter than its header";
    return false;
  }
  uint32_t n;
  std::memcpy(&n, b.data() + 4, 4);
  if (8 + static_cast<size_t>(n) > b.size() || (b.size() - 8 - n) % sizeof(float) != 0) {
    *error = "weights payload: architecture length " + std::to_string(n) + " does not fit " + std::to_string(b.size()) +
             " bytes";
    return false;
  }
  architecture->assign(reinterpret_cast<const char*>(b.data() + 8), n);
  params->resize(static_cast<Eigen::Index>((b.size() - 8 - n) / sizeof(float)));
  // (an empty vector's data() may be null, which memcpy must not see, even for 0 bytes)
  if (params->size()) std::memcpy(params->data(), b.data() + 8 + n, params->size() * sizeof(float));
  for (Eigen::Index i = 0; i < params->size(); ++i) {
    if (!std::isfinite((*params)[i])) {
      *error = "weights payload: parameter " + std::to_string(i) + " is not finite";
      return false;
    }
  }
  return true;
}

}  // namespace evolve
