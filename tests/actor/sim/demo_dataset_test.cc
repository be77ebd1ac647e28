// HDF5 demonstrations: write/read round trip in the robomimic layout, and error paths.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "actor/sim/demo_dataset.h"

namespace evolve {
namespace {

namespace fs = std::filesystem;

Demo MakeDemo(int n, int size, int salt) {
  Demo d;
  d.task_index = salt % 10;
  d.task_name = "task_" + std::to_string(salt);
  d.instruction = "put the bowl on the plate";
  d.init_seed = 1000000 + salt;
  d.image_size = size;
  for (int t = 0; t < n; ++t) {
    for (int i = 0; i < 7; ++i) d.actions.push_back(0.01 * (t + i + salt));
    for (int i = 0; i < size * size * 3; ++i) {
      d.agentview.push_back(static_cast<uint8_t>(t + i + salt));
      d.eye_in_hand.push_back(static_cast<uint8_t>(3 * t + i));
    }
    for (int i = 0; i < 3; ++i) {
      d.ee_pos.push_back(t + 0.1 * i);
      d.ee_ori.push_back(-t - 0.1 * i);
    }
    d.gripper.push_back(0.04);
    d.gripper.push_back(0.04);
    d.rewards.push_back(t == n - 1);
    d.dones.push_back(t == n - 1);
  }
  return d;
}

class DemoDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("evolve_ds_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(DemoDatasetTest, RoundTripKeepsEveryArrayAndAttribute) {
  std::string error;
  auto w = DemoWriter::Create(Path("d.hdf5"), R"({"suite":"goal"})", "{}", &error);
  ASSERT_NE(w, nullptr) << error;
  const Demo a = MakeDemo(5, 8, 1), b = MakeDemo(3, 8, 2);
  w->Write(a);
  w->Write(b);
  EXPECT_FALSE(fs::exists(Path("d.hdf5"))) << "not in place before Close";
  ASSERT_TRUE(w->Close(&error)) << error;
  EXPECT_TRUE(fs::exists(Path("d.hdf5")));
  EXPECT_FALSE(fs::exists(Path("d.hdf5.partial")));

  auto r = DemoReader::Open(Path("d.hdf5"), &error);
  ASSERT_NE(r, nullptr) << error;
  EXPECT_EQ(r->num_demos(), 2);
  EXPECT_EQ(r->problem_info(), R"({"suite":"goal"})");
  const Demo a2 = r->Read(0), b2 = r->Read(1);
  EXPECT_EQ(a2.num_samples(), 5);
  EXPECT_EQ(b2.num_samples(), 3);
  EXPECT_EQ(a2.actions, a.actions);
  EXPECT_EQ(a2.agentview, a.agentview);
  EXPECT_EQ(a2.eye_in_hand, a.eye_in_hand);
  EXPECT_EQ(a2.ee_pos, a.ee_pos);
  EXPECT_EQ(a2.ee_ori, a.ee_ori);
  EXPECT_EQ(a2.gripper, a.gripper);
  EXPECT_EQ(a2.rewards, a.rewards);
  EXPECT_EQ(a2.dones, a.dones);
  EXPECT_EQ(a2.instruction, a.instruction);
  EXPECT_EQ(a2.task_name, a.task_name);
  EXPECT_EQ(a2.init_seed, a.init_seed);
  EXPECT_EQ(b2.image_size, 8);
  EXPECT_TRUE(a2.expert_actions.empty()) << "optional: absent when not written";
  EXPECT_THROW(r->Read(2), std::out_of_range);
}

TEST_F(DemoDatasetTest, ExpertActionsRoundTripAndMustMatchTheRows) {
  std::string error;
  auto w = DemoWriter::Create(Path("e.hdf5"), "{}", "{}", &error);
  ASSERT_NE(w, nullptr) << error;
  Demo a = MakeDemo(4, 4, 3);
  for (double v : a.actions) a.expert_actions.push_back(v - 0.5);
  w->Write(a);
  Demo bad = a;
  bad.expert_actions.pop_back();
  EXPECT_THROW(w->Write(bad), std::invalid_argument);
  ASSERT_TRUE(w->Close(&error)) << error;
  auto r = DemoReader::Open(Path("e.hdf5"), &error);
  ASSERT_NE(r, nullptr) << error;
  ASSERT_EQ(r->num_demos(), 1);
  const Demo a2 = r->Read(0);
  EXPECT_EQ(a2.expert_actions, a.expert_actions);
  EXPECT_EQ(a2.actions, a.actions);
}

TEST_F(DemoDatasetTest, UnclosedWriterLeavesNothingBehind) {
  std::string error;
  {
    auto w = DemoWriter::Create(Path("crash.hdf5"), "{}", "{}", &error);
    w->Write(MakeDemo(2, 4, 0));
  }  // destroyed without Close, as on an exception
  EXPECT_FALSE(fs::exists(Path("crash.hdf5")));
  EXPECT_FALSE(fs::exists(Path("crash.hdf5.partial")));
}

TEST_F(DemoDatasetTest, MissingOrForeignFilesAreClearErrors) {
  std::string error;
  EXPECT_EQ(DemoReader::Open(Path("none.hdf5"), &error), nullptr);
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
  std::ofstream(Path("text.hdf5")) << "not hdf5";
  EXPECT_EQ(DemoReader::Open(Path("text.hdf5"), &error), nullptr);
  EXPECT_NE(error.find("not an HDF5 file"), std::string::npos) << error;
  hid_t f = H5Fcreate(Path("empty.hdf5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(f);
  EXPECT_EQ(DemoReader::Open(Path("empty.hdf5"), &error), nullptr);
  EXPECT_NE(error.find("no 'data' group"), std::string::npos) << error;
}

TEST_F(DemoDatasetTest, TruncatedFileIsRejected) {
  std::string error;
  auto w = DemoWriter::Create(Path("t.hdf5"), "{}", "{}", &error);
  w->Write(MakeDemo(20, 16, 0));
  ASSERT_TRUE(w->Close(&error));
  const auto size = fs::file_size(Path("t.hdf5"));
  fs::resize_file(Path("t.hdf5"), size / 2);
  auto r = DemoReader::Open(Path("t.hdf5"), &error);
  if (r) {
    EXPECT_ANY_THROW(r->Read(0));
  } else {
    EXPECT_FALSE(error.empty());
  }
}

TEST_F(DemoDatasetTest, MalformedDemoNamesTheBadDataset) {
  std::string error;
  auto w = DemoWriter::Create(Path("m.hdf5"), "{}", "{}", &error);
  w->Write(MakeDemo(3, 4, 0));
  ASSERT_TRUE(w->Close(&error));
  hid_t f = H5Fopen(Path("m.hdf5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  H5Ldelete(f, "data/demo_0/obs/ee_pos", H5P_DEFAULT);
  H5Fclose(f);
  auto r = DemoReader::Open(Path("m.hdf5"), &error);
  ASSERT_NE(r, nullptr) << error;
  try {
    r->Read(0);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ee_pos"), std::string::npos) << e.what();
  }
}

TEST_F(DemoDatasetTest, UnwritableFolderIsAnError) {
  std::string error;
  EXPECT_EQ(DemoWriter::Create("/nonexistent_dir_evolve/x.hdf5", "{}", "{}", &error), nullptr);
  EXPECT_NE(error.find("cannot create"), std::string::npos);
}

TEST_F(DemoDatasetTest, InconsistentDemoIsRefused) {
  std::string error;
  auto w = DemoWriter::Create(Path("bad.hdf5"), "{}", "{}", &error);
  Demo d = MakeDemo(3, 4, 0);
  d.actions.pop_back();
  EXPECT_THROW(w->Write(d), std::invalid_argument);
}

}  // namespace
}  // namespace evolve
