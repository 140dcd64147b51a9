#pragma once
// The drive that the `navee drive` and `navee autoware` tests run: the tiny LLaVA fixtures, an exit table
// made for them (light state at 2, person in view at 4; traffic-light zone -> both, crosswalk -> person),
// and one frame image that a frames CSV refers to. Skips the test when ../shared is absent.

#include "support/profiling_fixture.hpp"
#include "support/source_tree.hpp"

#include <navee/ee/exit_table.hpp>
#include <navee/ee/model_identity.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace navee::test {

class DriveFixture : public ::testing::Test {
 protected:
  // Writes dir_/exits.yaml and dir_/f.png, and dir_/frames.csv with `frames_csv` (paths relative to it).
  // The table is for the tiny LLaVA fixtures, or for `model` + `mmproj` when given (the caller has made them).
  void prepare(const std::string& frames_csv, const std::string& model = "", const std::string& mmproj = "") {
    for (const char* f : {kTextModel, kMmproj15, "fixtures/images/tile336.png"})
      if (!std::filesystem::exists(shared_path(f)))
        GTEST_SKIP() << "shared data not found: " << shared_path(f) << " (clone ../shared beside the project)";
    model_ = model.empty() ? shared_path(kTextModel).string() : model;
    mmproj_ = mmproj.empty() ? shared_path(kMmproj15).string() : mmproj;
    ExitTable t;
    t.model = identify_model_files(model_, *LlamaModel::load(model_), mmproj_);
    t.tasks = {{"traffic_light_state", 2, "paper"}, {"waymo_person", 4, "paper"}};
    t.contexts = {{"traffic_light_zone", {"traffic_light_state", "waymo_person"}}, {"crosswalk", {"waymo_person"}}};
    save_exit_table(dir_ / "exits.yaml", t);
    std::filesystem::copy_file(shared_path("fixtures/images/tile336.png"), dir_ / "f.png");
    write_text(dir_ / "frames.csv", frames_csv);
  }
  std::filesystem::path sample_map() const { return source_dir() / "data/maps/autoware_sample_map.osm"; }
  std::filesystem::path sample_route() const { return source_dir() / "data/nav/autoware_sample_route.json"; }
  std::filesystem::path sample_drive() const { return source_dir() / "data/nav/autoware_sample_drive.csv"; }

  TempDir dir_;
  std::string model_, mmproj_;
};

}  // namespace navee::test
