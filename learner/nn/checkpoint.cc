#include "learner/nn/checkpoint.h"

#include "learner/nn/atomic_file.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace evolve::nn {
namespace {

constexpr char kMagic[8] = {'E', 'V', 'O', 'L', 'V', 'E', 'C', 'K'};
constexpr uint32_t kVersion = 1;

template <typename T>
void Put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(v));
}
void PutString(std::string* out, const std::string& s) {
  Put<uint64_t>(out, s.size());
  out->append(s);
}
void PutVec(std::string* out, const Vec& v) {
  Put<uint64_t>(out, static_cast<uint64_t>(v.size()));
  out->append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
}

struct Reader {
  const std::string& buf;
  size_t pos = 0;
  bool Take(void* dst, size_t n) {
    if (pos + n > buf.size()) return false;
    std::memcpy(dst, buf.data() + pos, n);
    pos += n;
    return true;
  }
  template <typename T>
  bool Get(T* v) { return Take(v, sizeof(T)); }
  bool GetString(std::string* s) {
    uint64_t n;
    if (!Get(&n) || pos + n > buf.size()) return false;
    s->assign(buf.data() + pos, n);
    pos += n;
    return true;
  }
  bool GetVec(Vec* v) {
    uint64_t n;
    if (!Get(&n) || n > (buf.size() - pos) / sizeof(float)) return false;
    v->resize(static_cast<Eigen::Index>(n));
    return Take(v->data(), n * sizeof(float));
  }
};

}  // namespace

int ArchitectureField(const std::string& arch, const std::string& kind, const std::string& key) {
  if (arch.rfind(kind + " ", 0) != 0) {
    throw std::invalid_argument("expected a " + kind + " checkpoint, got architecture '" + arch + "'");
  }
  const auto pos = arch.find(" " + key + "=");
  if (pos == std::string::npos) throw std::invalid_argument("architecture lacks " + key + ": '" + arch + "'");
  return std::stoi(arch.substr(pos + key.size() + 2));
}

uint64_t Fnv1a64(const void* data, size_t size, uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

bool SaveCheckpoint(const std::string& path, const Checkpoint& c, std::string* error) {
  std::string payload;
  PutVec(&payload, c.params);
  Put<uint32_t>(&payload, static_cast<uint32_t>(c.extra.size()));
  for (const Vec& e : c.extra) PutVec(&payload, e);
  PutString(&payload, c.metadata);
  std::string header(kMagic, sizeof(kMagic));
  Put<uint32_t>(&header, kVersion);
  PutString(&header, c.architecture);
  Put<uint64_t>(&header, static_cast<uint64_t>(c.params.size()));
  Put<uint64_t>(&header, payload.size());
  Put<uint64_t>(&header, Fnv1a64(payload.data(), payload.size()));
  return AtomicWriteFile(path, header + payload, error);
}

bool LoadCheckpoint(const std::string& path, const std::string& expected_architecture, Checkpoint* c,
                    std::string* error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *error = "cannot open checkpoint " + path;
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string buf = ss.str();
  Reader r{buf};
  char magic[8];
  uint32_t version = 0;
  uint64_t count = 0, payload_size = 0, checksum = 0;
  if (!r.Take(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) {
    *error = path + " is not an EVOLVE checkpoint (bad magic)";
    return false;
  }
  if (!r.Get(&version) || version != kVersion) {
    *error = path + ": unsupported checkpoint format version " + std::to_string(version) + " (this build reads " +
             std::to_string(kVersion) + ")";
    return false;
  }
  if (!r.GetString(&c->architecture) || !r.Get(&count) || !r.Get(&payload_size) || !r.Get(&checksum)) {
    *error = path + ": truncated checkpoint header";
    return false;
  }
  if (!expected_architecture.empty() && c->architecture != expected_architecture) {
    *error = path + ": architecture '" + c->architecture + "' does not match the expected '" + expected_architecture + "'";
    return false;
  }
  if (buf.size() - r.pos < payload_size) {
    *error = path + ": truncated checkpoint (" + std::to_string(buf.size() - r.pos) + " of " +
             std::to_string(payload_size) + " payload bytes)";
    return false;
  }
  if (Fnv1a64(buf.data() + r.pos, payload_size) != checksum) {
    *error = path + ": checksum mismatch (the file was altered or damaged)";
    return false;
  }
  uint32_t num_extra = 0;
  if (!r.GetVec(&c->params) || static_cast<uint64_t>(c->params.size()) != count || !r.Get(&num_extra)) {
    *error = path + ": malformed parameter section";
    return false;
  }
  c->extra.assign(num_extra, Vec());
  for (auto& e : c->extra)
    if (!r.GetVec(&e)) {
      *error = path + ": malformed extra section";
      return false;
    }
  if (!r.GetString(&c->metadata)) {
    *error = path + ": malformed metadata";
    return false;
  }
  return true;
}

std::string IterationCheckpointName(int iterations) {
  char name[40];
  std::snprintf(name, sizeof name, "policy_iter_%04d.ckpt", iterations);
  return name;
}

}  // namespace evolve::nn
