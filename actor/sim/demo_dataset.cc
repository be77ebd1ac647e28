#include "actor/sim/demo_dataset.h"

#include <hdf5.h>

#include <cstdio>
#include <stdexcept>

namespace evolve {
namespace {

void Check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5: " + what + " failed");
}

void WriteStringAttr(hid_t obj, const char* name, const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  Check(H5Awrite(attr, type, value.empty() ? "" : value.c_str()), std::string("attribute ") + name);
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

template <typename T>
void WriteScalarAttr(hid_t obj, const char* name, hid_t type, T value) {
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  Check(H5Awrite(attr, type, &value), std::string("attribute ") + name);
  H5Aclose(attr);
  H5Sclose(space);
}

bool ReadStringAttr(hid_t obj, const char* name, std::string* out) {
  if (H5Aexists(obj, name) <= 0) return false;
  hid_t attr = H5Aopen(obj, name, H5P_DEFAULT);
  hid_t type = H5Aget_type(attr);
  if (H5Tget_class(type) != H5T_STRING) {
    H5Tclose(type);
    H5Aclose(attr);
    return false;
  }
  const size_t size = H5Tget_size(type);
  std::string s(size, '\0');
  hid_t mem = H5Tcopy(H5T_C_S1);
  H5Tset_size(mem, size);
  const bool ok = H5Aread(attr, mem, s.data()) >= 0;
  H5Tclose(mem);
  H5Tclose(type);
  H5Aclose(attr);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  *out = s;
  return ok;
}

template <typename T>
bool ReadScalarAttr(hid_t obj, const char* name, hid_t type, T* out) {
  if (H5Aexists(obj, name) <= 0) return false;
  hid_t attr = H5Aopen(obj, name, H5P_DEFAULT);
  const bool ok = H5Aread(attr, type, out) >= 0;
  H5Aclose(attr);
  return ok;
}

// Writes a dataset of `dims`, gzip-compressed in chunks of one row when large.
void WriteDataset(hid_t group, const char* name, hid_t type, const std::vector<hsize_t>& dims, const void* data) {
  hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
  hsize_t elements = 1;
  for (auto d : dims) elements *= d;
  if (elements > 4096 && dims[0] > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;
    H5Pset_chunk(plist, static_cast<int>(chunk.size()), chunk.data());
    H5Pset_shuffle(plist);
    H5Pset_deflate(plist, 4);
  }
  hid_t ds = H5Dcreate2(group, name, type, space, H5P_DEFAULT, plist, H5P_DEFAULT);
  if (ds < 0) throw std::runtime_error(std::string("HDF5: cannot create dataset ") + name);
  Check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), std::string("writing ") + name);
  H5Dclose(ds);
  H5Pclose(plist);
  H5Sclose(space);
}

// Reads a dataset, checking its rank and leading dimension; returns the dims.
template <typename T>
std::vector<hsize_t> ReadDataset(hid_t group, const std::string& where, const char* name, hid_t type,
                                 int rank, std::vector<T>* out) {
  if (H5Lexists(group, name, H5P_DEFAULT) <= 0) throw std::runtime_error(where + ": missing dataset '" + name + "'");
  hid_t ds = H5Dopen2(group, name, H5P_DEFAULT);
  hid_t space = H5Dget_space(ds);
  const int r = H5Sget_simple_extent_ndims(space);
  if (r != rank) {
    H5Sclose(space);
    H5Dclose(ds);
    throw std::runtime_error(where + "/" + name + ": expected rank " + std::to_string(rank) + ", got " + std::to_string(r));
  }
  std::vector<hsize_t> dims(rank);
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  hsize_t n = 1;
  for (auto d : dims) n *= d;
  out->resize(n);
  const herr_t st = n ? H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out->data()) : 0;
  H5Sclose(space);
  H5Dclose(ds);
  if (st < 0) throw std::runtime_error(where + "/" + name + ": unreadable (wrong type or corrupt)");
  return dims;
}

struct QuietErrors {  // HDF5 prints its own error stack unless told not to
  QuietErrors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const QuietErrors kQuiet;

}  // namespace

std::unique_ptr<DemoWriter> DemoWriter::Create(const std::string& path, const std::string& problem_info,
                                               const std::string& env_args, std::string* error) {
  std::unique_ptr<DemoWriter> w(new DemoWriter());
  w->path_ = path;
  w->file_ = H5Fcreate((path + ".partial").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (w->file_ < 0) {
    *error = "cannot create " + path + ".partial (is the folder there and writable?)";
    return nullptr;
  }
  w->data_ = H5Gcreate2(w->file_, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  WriteStringAttr(w->data_, "problem_info", problem_info);
  WriteStringAttr(w->data_, "env_args", env_args);
  WriteScalarAttr<int>(w->data_, "format_version", H5T_NATIVE_INT, 1);
  return w;
}

DemoWriter::~DemoWriter() {
  if (data_ >= 0) H5Gclose(data_);
  if (file_ >= 0) {
    H5Fclose(file_);
    std::remove((path_ + ".partial").c_str());  // not closed: incomplete, never left as if done
  }
}

void DemoWriter::Write(const Demo& d) {
  const hsize_t n = d.num_samples(), s = d.image_size;
  if (d.actions.size() != n * 7 || d.agentview.size() != n * s * s * 3 || d.eye_in_hand.size() != n * s * s * 3 ||
      d.ee_pos.size() != n * 3 || d.ee_ori.size() != n * 3 || d.gripper.size() != n * 2 || d.dones.size() != n ||
      (!d.expert_actions.empty() && d.expert_actions.size() != n * 7)) {
    throw std::invalid_argument("demo arrays disagree with num_samples " + std::to_string(n));
  }
  const std::string name = "demo_" + std::to_string(count_);
  hid_t g = H5Gcreate2(data_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  WriteScalarAttr<long long>(g, "num_samples", H5T_NATIVE_LLONG, static_cast<long long>(n));
  WriteScalarAttr<int>(g, "task_index", H5T_NATIVE_INT, d.task_index);
  WriteScalarAttr<unsigned long long>(g, "init_seed", H5T_NATIVE_ULLONG, d.init_seed);
  WriteStringAttr(g, "task_name", d.task_name);
  WriteStringAttr(g, "language_instruction", d.instruction);
  WriteDataset(g, "actions", H5T_NATIVE_DOUBLE, {n, 7}, d.actions.data());
  if (!d.expert_actions.empty()) WriteDataset(g, "expert_actions", H5T_NATIVE_DOUBLE, {n, 7}, d.expert_actions.data());
  WriteDataset(g, "rewards", H5T_NATIVE_DOUBLE, {n}, d.rewards.data());
  WriteDataset(g, "dones", H5T_NATIVE_UINT8, {n}, d.dones.data());
  hid_t obs = H5Gcreate2(g, "obs", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  WriteDataset(obs, "agentview_rgb", H5T_NATIVE_UINT8, {n, s, s, 3}, d.agentview.data());
  WriteDataset(obs, "eye_in_hand_rgb", H5T_NATIVE_UINT8, {n, s, s, 3}, d.eye_in_hand.data());
  WriteDataset(obs, "ee_pos", H5T_NATIVE_DOUBLE, {n, 3}, d.ee_pos.data());
  WriteDataset(obs, "ee_ori", H5T_NATIVE_DOUBLE, {n, 3}, d.ee_ori.data());
  WriteDataset(obs, "gripper_states", H5T_NATIVE_DOUBLE, {n, 2}, d.gripper.data());
  H5Gclose(obs);
  H5Gclose(g);
  ++count_;
  total_ += n;
}

bool DemoWriter::Close(std::string* error) {
  WriteScalarAttr<long long>(data_, "total", H5T_NATIVE_LLONG, total_);
  WriteScalarAttr<int>(data_, "num_demos", H5T_NATIVE_INT, count_);
  H5Gclose(data_);
  data_ = -1;
  const bool closed = H5Fclose(file_) >= 0;
  file_ = -1;
  if (!closed || std::rename((path_ + ".partial").c_str(), path_.c_str()) != 0) {
    *error = "could not finish writing " + path_;
    std::remove((path_ + ".partial").c_str());
    return false;
  }
  return true;
}

std::unique_ptr<DemoReader> DemoReader::Open(const std::string& path, std::string* error) {
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    FILE* f = std::fopen(path.c_str(), "rb");
    *error = f ? path + " is not an HDF5 file" : "cannot open " + path + " (no such file or not readable)";
    if (f) std::fclose(f);
    return nullptr;
  }
  std::unique_ptr<DemoReader> r(new DemoReader());
  r->path_ = path;
  r->file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (r->file_ < 0) {
    *error = "cannot open HDF5 file " + path;
    return nullptr;
  }
  if (H5Lexists(r->file_, "data", H5P_DEFAULT) <= 0) {
    *error = path + ": no 'data' group (not a robomimic/LIBERO demonstration file)";
    return nullptr;
  }
  hid_t data = H5Gopen2(r->file_, "data", H5P_DEFAULT);
  int num = 0;
  const bool ok = ReadScalarAttr<int>(data, "num_demos", H5T_NATIVE_INT, &num) &&
                  ReadStringAttr(data, "problem_info", &r->problem_info_);
  H5Gclose(data);
  if (!ok || num < 0) {
    *error = path + ": data/ lacks the num_demos or problem_info attribute (incomplete file?)";
    return nullptr;
  }
  r->num_demos_ = num;
  return r;
}

DemoReader::~DemoReader() {
  if (file_ >= 0) H5Fclose(file_);
}

Demo DemoReader::Read(int index) const {
  if (index < 0 || index >= num_demos_) {
    throw std::out_of_range(path_ + ": demo index must be in [0, " + std::to_string(num_demos_) + "), got " +
                            std::to_string(index));
  }
  const std::string where = path_ + ":data/demo_" + std::to_string(index);
  hid_t g = H5Gopen2(file_, ("data/demo_" + std::to_string(index)).c_str(), H5P_DEFAULT);
  if (g < 0) throw std::runtime_error(where + " is missing");
  Demo d;
  long long n = -1;
  const bool attrs = ReadScalarAttr<long long>(g, "num_samples", H5T_NATIVE_LLONG, &n) &&
                     ReadScalarAttr<int>(g, "task_index", H5T_NATIVE_INT, &d.task_index) &&
                     ReadStringAttr(g, "task_name", &d.task_name) &&
                     ReadStringAttr(g, "language_instruction", &d.instruction);
  unsigned long long seed = 0;
  ReadScalarAttr<unsigned long long>(g, "init_seed", H5T_NATIVE_ULLONG, &seed);
  d.init_seed = seed;
  try {
    if (!attrs) throw std::runtime_error(where + ": missing num_samples/task_index/task_name/language_instruction");
    auto check_rows = [&](const std::vector<hsize_t>& dims, const char* name) {
      if (static_cast<long long>(dims[0]) != n)
        throw std::runtime_error(where + "/" + name + ": " + std::to_string(dims[0]) + " rows, num_samples says " + std::to_string(n));
    };
    check_rows(ReadDataset(g, where, "actions", H5T_NATIVE_DOUBLE, 2, &d.actions), "actions");
    if (H5Lexists(g, "expert_actions", H5P_DEFAULT) > 0) {
      check_rows(ReadDataset(g, where, "expert_actions", H5T_NATIVE_DOUBLE, 2, &d.expert_actions), "expert_actions");
      if (d.expert_actions.size() != static_cast<size_t>(n) * 7)
        throw std::runtime_error(where + "/expert_actions: expected N x 7");
    }
    check_rows(ReadDataset(g, where, "rewards", H5T_NATIVE_DOUBLE, 1, &d.rewards), "rewards");
    check_rows(ReadDataset(g, where, "dones", H5T_NATIVE_UINT8, 1, &d.dones), "dones");
    hid_t obs = H5Gopen2(g, "obs", H5P_DEFAULT);
    if (obs < 0) throw std::runtime_error(where + ": missing group 'obs'");
    auto dims = ReadDataset(obs, where + "/obs", "agentview_rgb", H5T_NATIVE_UINT8, 4, &d.agentview);
    check_rows(dims, "obs/agentview_rgb");
    d.image_size = static_cast<int>(dims[1]);
    if (dims[1] != dims[2] || dims[3] != 3) throw std::runtime_error(where + "/obs/agentview_rgb: expected N x S x S x 3");
    check_rows(ReadDataset(obs, where + "/obs", "eye_in_hand_rgb", H5T_NATIVE_UINT8, 4, &d.eye_in_hand), "obs/eye_in_hand_rgb");
    check_rows(ReadDataset(obs, where + "/obs", "ee_pos", H5T_NATIVE_DOUBLE, 2, &d.ee_pos), "obs/ee_pos");
    check_rows(ReadDataset(obs, where + "/obs", "ee_ori", H5T_NATIVE_DOUBLE, 2, &d.ee_ori), "obs/ee_ori");
    check_rows(ReadDataset(obs, where + "/obs", "gripper_states", H5T_NATIVE_DOUBLE, 2, &d.gripper), "obs/gripper_states");
    H5Gclose(obs);
    if (d.actions.size() != static_cast<size_t>(n) * 7) throw std::runtime_error(where + "/actions: expected N x 7");
  } catch (...) {
    H5Gclose(g);
    throw;
  }
  H5Gclose(g);
  return d;
}

}  // namespace evolve
