// Plain CSV: columns by header name in any order, quoting, optional box, split and id, and per-row
// problems with their line numbers; header mistakes are fatal.

#include <navee/core/error.hpp>
#include <navee/io/dataset_import.hpp>

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace navee {
namespace {

using test::write_text;

void expect_problem(const Manifest& m, int line, const std::string& fragment) {
  for (const auto& p : m.problems) {
    if (p.line != line) continue;
    EXPECT_NE(p.message.find(fragment), std::string::npos) << "line " << line << ": " << p.message;
    return;
  }
  ADD_FAILURE() << "no problem at line " << line << ":\n" << format_problems(m.problems, 100);
}

TEST(ImportCsv, ColumnsByNameQuotingAndProblemsByLine) {
  test::TempDir dir;
  write_text(dir / "img/a.jpg", "x");
  write_text(dir / "img/b, c.jpg", "x");
  write_text(dir / "labels.csv",
             "# exported by hand\n"                                             // 1
             "label,image,task,x,y,w,h,split,id\n"                              // 2
             "yes,img/a.jpg,pedestrian,1,2,3.5,4,test,ped-1\n"                  // 3
             "\"no\",\"img/b, c.jpg\",pedestrian,,,,,,\r\n"                      // 4
             "\n"                                                               // 5
             "yes,img/a.jpg,pedestrian,1,2,,4,,\n"                              // 6
             "yes,img/a.jpg,pedestrian,1,two,3,4,,\n"                           // 7
             "yes,img/a.jpg,pedestrian\n"                                       // 8
             "yes,img/a.jpg,pedestrian,,,,,holdout,\n"                          // 9
             "yes,img/missing.jpg,pedestrian,,,,,,\n"                           // 10
             "no,img/a.jpg,pedestrian,,,,,,ped-1\n"                             // 11
             "\"yes,img/a.jpg,pedestrian,,,,,,\n"                               // 12
             "yes,img/a.jpg,pedestrian,0,0,inf,4,,\n"                           // 13
             ",img/a.jpg,pedestrian,,,,,,\n"                                    // 14
             "yes,img/a.jpg,pedestrian,-5,0,3,4,val,\n");                       // 15
  const Manifest m = import_csv(dir / "labels.csv");
  ASSERT_EQ(m.records.size(), 2u) << format_problems(m.problems, 100);
  const ManifestRecord& a = m.records[0];
  EXPECT_EQ(a.id, "ped-1");
  EXPECT_EQ(a.line, 3);
  EXPECT_EQ(a.image, dir / "img/a.jpg");
  EXPECT_EQ(a.task, "pedestrian");
  EXPECT_EQ(a.label, "yes");
  ASSERT_TRUE(a.box.has_value());
  EXPECT_EQ(a.box->width, 3.5);
  EXPECT_EQ(a.split, Split::Test);
  EXPECT_TRUE(a.split_given);
  const ManifestRecord& b = m.records[1];
  EXPECT_EQ(b.id, "4");  // no id: the line number
  EXPECT_EQ(b.image, dir / "img/b, c.jpg");
  EXPECT_EQ(b.label, "no");
  EXPECT_FALSE(b.box.has_value());
  EXPECT_FALSE(b.split_given);
  EXPECT_EQ(b.split, split_for_id("4"));

  expect_problem(m, 6, "needs all of x, y, w, h");
  expect_problem(m, 7, "box y 'two' is not a number");
  expect_problem(m, 8, "3 fields, the header has 9");
  expect_problem(m, 9, "unknown split 'holdout'");
  expect_problem(m, 10, "not found");
  expect_problem(m, 11, "duplicate id 'ped-1'");
  expect_problem(m, 12, "unterminated quoted field");
  expect_problem(m, 13, "width is not a finite number");
  expect_problem(m, 14, "empty label");
  expect_problem(m, 15, "left of or above");
  EXPECT_EQ(m.problems.size(), 10u) << format_problems(m.problems, 100);
  EXPECT_EQ(m.lines_read, 15);
}

TEST(ImportCsv, MinimalHeaderAndImageRoot) {
  test::TempDir dir;
  write_text(dir / "frames/f1.png", "x");
  write_text(dir / "lists/l.csv", "image,task,label\nf1.png,vehicle,yes\n");
  ImportOptions options;
  options.image_root = dir / "frames";
  const Manifest m = import_csv(dir / "lists/l.csv", options);
  ASSERT_EQ(m.records.size(), 1u) << format_problems(m.problems);
  EXPECT_EQ(m.records[0].image, dir / "frames/f1.png");
  EXPECT_EQ(m.records[0].id, "2");
}

TEST(ImportCsv, StrictAndHeaderErrors) {
  test::TempDir dir;
  const auto path = dir / "l.csv";
  write_text(path, "image,task,label\na.png,t,l\n");
  ImportOptions strict;
  strict.strict = true;
  try {
    (void)import_csv(path, strict);
    FAIL() << "expected navee::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("l.csv:2"), std::string::npos) << e.what();
  }
  const std::vector<std::pair<std::string, std::string>> headers = {
      {"image,task,lable\n", "unknown column 'lable'"},
      {"image,task\n", "missing column 'label'"},
      {"image,task,label,x,y\n", "needs all of x, y, w, h"},
      {"image,task,label,task\n", "column 'task' twice"},
      {"\n# only a comment\n", "empty CSV"},
  };
  for (const auto& [text, expected] : headers) {
    write_text(path, text);
    try {
      (void)import_csv(path);
      ADD_FAILURE() << "accepted header " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW((void)import_csv(dir / "absent.csv"), Error);
}

}  // namespace
}  // namespace navee
