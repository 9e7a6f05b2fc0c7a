// The `amflat` binary on bad input, for every subcommand: exit code 2, a message naming the file
// (and the field, line or column), no output left behind (neither OUT nor a temporary file of it), never a
// signal, a hang or a huge allocation. Every run is under `ulimit -v 4000000` and `timeout 20`.
//
// Cases already covered by test_cli*.cpp are not repeated here (e.g. simulate --duration 1e9 /
// nan / -1, flatmap's uneven spacing, q3..d2q3 columns and missing 'cz', simulate's missing
// 'tau2', track's --rate 0 and a missing --trajectory file, waypoints --time-limit 0).
#include "bad_input_harness.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace amflat {
namespace {

using namespace amflat::testing;
using namespace amflat::bad_input;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// The subcommands that read each kind of file

// Every subcommand reading the scene `scene_path` (the other inputs valid).
std::vector<Case> scene_readers(const std::string& scene_path, const std::string& tag,
                                const std::vector<std::string>& mentions) {
  const std::string sim = fresh_out(tag + "_simulate.csv"), flat = fresh_out(tag + "_flatmap.csv"),
                    dir = fresh_out(tag + "_track"), way = fresh_out(tag + "_waypoints.csv"),
                    plan = fresh_out(tag + "_plan"), report = fresh_out(tag + "_verify.json");
  return {
      {"plan", "plan " + scene_path + " --out " + plan, plan, true, mentions},
      // The trajectory does not exist either: the scene is read first, and named.
      {"verify", "verify " + scene_path + " " + report + ".csv --out " + report, report, false, mentions},
      {"check-scene", "check-scene " + scene_path, "", false, mentions},
      {"simulate", "simulate " + scene_path + " --duration 1 --out " + sim, sim, false, mentions},
      {"flatmap", "flatmap " + scene_path + " " + scene("flat/paper_delivery_move.csv") + " --out " + flat, flat, false,
       mentions},
      {"track", "track " + scene_path + " --out " + dir, dir, true, mentions},
      {"waypoints", "waypoints " + scene_path + " --out " + way, way, false, mentions},
  };
}

// simulate --inputs INPUTS, flatmap SCENE FLAT and track --trajectory FLAT; an empty path leaves
// that reader out.
std::vector<Case> csv_readers(const std::string& inputs, const std::vector<std::string>& inputs_mentions,
                              const std::string& flat, const std::vector<std::string>& flat_mentions,
                              const std::string& tag, const std::string& scene_path = scene("paper_delivery.yaml")) {
  std::vector<Case> cases;
  if (!inputs.empty()) {
    const std::string out = fresh_out(tag + "_simulate.csv");
    cases.push_back({"simulate --inputs", "simulate " + scene_path + " --inputs " + inputs + " --duration 1 --out " + out,
                     out, false, inputs_mentions});
  }
  if (!flat.empty()) {
    const std::string out = fresh_out(tag + "_flatmap.csv"), dir = fresh_out(tag + "_track");
    cases.push_back({"flatmap FLAT", "flatmap " + scene_path + " " + flat + " --out " + out, out, false, flat_mentions});
    cases.push_back({"track --trajectory", "track " + scene_path + " --trajectory " + flat + " --out " + dir, dir, true,
                     flat_mentions});
  }
  return cases;
}

// The same file for all three CSV readers.
std::vector<Case> csv_readers(const std::string& csv, const std::vector<std::string>& mentions, const std::string& tag) {
  return csv_readers(csv, mentions, csv, mentions, tag);
}

std::vector<Case> operator+(std::vector<Case> a, const std::vector<Case>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const std::string kScene = scene("paper_delivery.yaml");

// =============================================================================================
// Scene files: every subcommand

TEST(SceneFileBadInput, NonexistentFile) {
  const std::string path = missing_file("no_such_scene.yaml");
  expect_all_rejected(scene_readers(path, "scene_missing", {path + ": cannot open the file (No such file or directory)"}));
}

TEST(SceneFileBadInput, DirectoryInsteadOfAFile) {
  const std::string path = make_directory("scene_dir.yaml");
  expect_all_rejected(scene_readers(path, "scene_dir", {path + ": is a directory, not a scene file"}));
}

TEST(SceneFileBadInput, UnreadableFile) {
  const std::string path = unreadable_copy("scene_unreadable.yaml", kScene);
  if (path.empty()) GTEST_SKIP() << "this process can read a mode-000 file (root): nothing to test";
  expect_all_rejected(scene_readers(path, "scene_unreadable", {path + ": cannot open the file (Permission denied)"}));
}

TEST(SceneFileBadInput, EmptyFile) {
  const std::string path = write_file("scene_empty.yaml", "");
  expect_all_rejected(scene_readers(path, "scene_empty", {path + ": the file is empty"}));
}

// A scene file beyond the stated cap (16 MB) is refused before it is parsed: 700 000 primitives
// (45 MB) used to take 35 s of parsing in check-scene.
TEST(SceneFileBadInput, AFileBeyondTheSizeCapIsRefusedBeforeParsing) {
  const std::string path =
      write_file("scene_huge.yaml", read_text(scene("paper_delivery.yaml")) + std::string(16'000'000, '#') + "\n");
  const auto outcomes =
      expect_all_rejected(scene_readers(path, "scene_huge", {path + ": more than 16 MB, the most a scene file may hold"}));
  for (const Outcome& o : outcomes) EXPECT_LT(o.seconds, 10.0);
}

TEST(SceneFileBadInput, OnlyCommentsAndBlankLines) {
  const std::string path = write_file("scene_comments.yaml", "\n  \n# nothing here\n\n");
  expect_all_rejected(scene_readers(path, "scene_comments", {path + ": the scene is empty"}));
}

TEST(SceneFileBadInput, BinaryGarbage) {
  for (const unsigned seed : {1u, 2u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const std::string path = write_file("scene_garbage" + std::to_string(seed) + ".yaml", garbage(seed, 4096));
    const auto outcomes = expect_all_rejected(scene_readers(path, "scene_garbage", {path + ":"}));
    for (const Outcome& o : outcomes) EXPECT_TRUE(names_line_and_column(o.output, path)) << shorten(o.output);
  }
}

TEST(SceneFileBadInput, HugeLine) {
  // A 512 KB value where a number belongs: named with its line, column and field, and quoted short.
  const std::string path = scene_variant("scene_huge_line.yaml", "tilt_max: 0.6", "tilt_max: " + std::string(512 << 10, 'x'));
  const auto outcomes =
      expect_all_rejected(scene_readers(path, "scene_huge_line", {path + ":18:15: robot.limits.tilt_max: expected a number"}));
  for (const Outcome& o : outcomes) EXPECT_LT(o.output.size(), 10000u) << "the message quotes the whole value";
}

TEST(SceneFileBadInput, HugeLineWithoutNewline) {
  const std::string path = write_file("scene_one_huge_line.yaml", std::string(512 << 10, 'x'));
  expect_all_rejected(scene_readers(path, "scene_one_huge_line", {path + ":1:1: expected a map (key: value)"}));
}

TEST(SceneFileBadInput, YamlSyntaxError) {
  const std::string path = scene_variant("scene_syntax.yaml", "thrust: [2.0, 80.0]", "thrust: [2.0, 80.0");
  expect_all_rejected(scene_readers(path, "scene_syntax", {path + ":18:5: <syntax>: invalid YAML"}));
}

TEST(SceneFileBadInput, UnknownKey) {
  const std::string path = scene_variant("scene_unknown.yaml", "tilt_max: 0.6", "tilt_maks: 0.6");
  expect_all_rejected(scene_readers(
      path, "scene_unknown", {path + ":18:5: robot.limits.tilt_maks: unknown field 'tilt_maks' (did you mean 'tilt_max'?)"}));
}

TEST(SceneFileBadInput, WrongType) {
  const std::string path = scene_variant("scene_type.yaml", "mass: 2.7", "mass: [2.7]");
  expect_all_rejected(scene_readers(path, "scene_type", {path + ":13:11: robot.base.mass: expected a number, got a list"}));
}

TEST(SceneFileBadInput, JointCountMismatchInsideTheScene) {
  const std::string path = scene_variant("scene_k3.yaml", "q: [-1.2, 0.6]}\n  via", "q: [-1.2, 0.6, 0.1]}\n  via");
  expect_all_rejected(
      scene_readers(path, "scene_k3", {path + ":50:40: task.start.q: has 3 values but the arm has k = 2 links"}));
}

// =============================================================================================
// Scene files: the range of YAML and schema errors (check-scene; the loader is shared)

TEST(CheckSceneBadInput, SyntaxErrorsAreNamedWithLineAndColumn) {
  struct Variant {
    std::string name, from, to, mention;
  };
  const std::vector<Variant> variants = {
      {"indent", "    mass: 2.7", "      mass: 2.7", ":14:5: <syntax>: invalid YAML: end of map not found"},
      {"tab", "    mass: 2.7", "\tmass: 2.7", ":13:1: <syntax>: invalid YAML: a tab in the indentation (YAML indents with spaces only)"},
      {"tab_after_spaces", "    mass: 2.7", "  \t  mass: 2.7", ":13:1: <syntax>: invalid YAML: a tab in the indentation"},
      {"colon", "tilt_max: 0.6", "tilt_max: : 0.6", ":18:15: <syntax>: invalid YAML: illegal map value"},
      {"comma", "name: paper_delivery", ", name: paper_delivery", ":4:1: <syntax>: invalid YAML: unexpected"},
      {"alias", "name: paper_delivery", "name: *nope", ":4:7: <syntax>: invalid YAML: the referenced anchor is not defined"},
      {"two_documents", "gravity: 9.81", "gravity: 9.81\n---\nname: other",
       ":10:1: <syntax>: invalid YAML: a scene file holds one YAML document"},
      {"nul", "mass: 2.7", std::string("mass: 2\0" "7", 9), ":13:12: a NUL byte (offset 557): a binary file, not a scene file"},
  };
  std::vector<Case> cases;
  for (const Variant& v : variants) {
    const std::string path = scene_variant("syntax_" + v.name + ".yaml", v.from, v.to);
    cases.push_back({v.name, "check-scene " + path, "", false, {path + v.mention}});
  }
  expect_all_rejected(cases);
}

// Scene text must be UTF-8: report.json is JSON, and a name with a stray byte once ended a
// whole plan in "[json.exception.type_error.316] invalid UTF-8 byte" after the planning.
TEST(CheckSceneBadInput, TextThatIsNotUtf8IsNamedBeforeAnyWork) {
  for (const auto& [bytes, offset] : {std::pair<std::string, std::string>{"\xff\xfe bad", "0xFF at offset 0"},
                                      {"ok \xc3", "0xC3 at offset 3"},           // cut short
                                      {"\xc0\xaf", "0xC0 at offset 0"},         // overlong '/'
                                      {"\xed\xa0\x80", "0xED at offset 0"}}) {  // a surrogate
    const std::string path = scene_variant("utf8_name.yaml", "name: paper_delivery", "name: \"" + bytes + "\"");
    const CommandResult check = run_amflat("check-scene " + path);
    EXPECT_EQ(check.exit_code, 2) << check.output;
    EXPECT_NE(check.output.find(path + ":4:7: name: not valid UTF-8 text (byte " + offset + ")"), std::string::npos)
        << check.output;
    const CommandResult plan = run_amflat("plan " + path + " --out " + temp("utf8_plan") + " --no-track");
    EXPECT_EQ(plan.exit_code, 2) << plan.output;
    EXPECT_FALSE(exists(temp("utf8_plan") + "/report.json"));
  }
  const std::string fine = scene_variant("utf8_fine.yaml", "name: paper_delivery", "name: \"Caf\xc3\xa9 \xe2\x9c\x93 \xf0\x9f\x9a\x81\"");
  EXPECT_EQ(run_amflat("check-scene " + fine).exit_code, 0);
}

TEST(CheckSceneBadInput, DeepNestingIsASyntaxErrorNotAStackOverflow) {
  const std::string lists = write_file("deep_lists.yaml", "a: " + std::string(100000, '[') + std::string(100000, ']') + "\n");
  std::string maps = "a: ";
  for (int i = 0; i < 50000; ++i) maps += "{a: ";
  maps += "1" + std::string(50000, '}') + "\n";
  const std::string nested_maps = write_file("deep_maps.yaml", maps);
  expect_all_rejected({{"lists", "check-scene " + lists, "", false, {lists + ":1:", "<syntax>: invalid YAML"}},
                       {"maps", "check-scene " + nested_maps, "", false, {nested_maps + ":1:", "<syntax>: invalid YAML"}}});
}

TEST(CheckSceneBadInput, SchemaErrorsNameTheField) {
  struct Variant {
    std::string name, from, to, mention;
  };
  const std::vector<Variant> variants = {
      {"unknown_top", "gravity: 9.81", "gravity: 9.81\ncolour: red",
       ":10:1: colour: unknown field 'colour'; allowed here: name, description, gravity, robot, world, task"},
      {"duplicate", "    mass: 2.7", "    mass: 2.7\n    mass: 2.8",
       ":14:5: robot.base.mass: duplicate key 'mass' (first written on line 13)"},
      {"text_for_number", "tilt_max: 0.6", "tilt_max: abc", ":18:15: robot.limits.tilt_max: expected a number, got 'abc'"},
      {"quoted_junk", "tilt_max: 0.6", "tilt_max: \"0.6x\"", ":18:15: robot.limits.tilt_max: expected a number, got '0.6x'"},
      {"map_for_inertia", "inertia: [0.03, 0.03, 0.05]", "inertia: {x: 1}", ":14:14: robot.base.inertia: expected 3 numbers"},
      {"list_for_text", "name: paper_delivery", "name: [a, b]", ":4:7: name: expected a text string, got a list of 2 values"},
      {"nan", "gravity: 9.81", "gravity: .nan", ":9:10: gravity: must be a finite number (got '.nan')"},
      {"inf", "tilt_max: 0.6", "tilt_max: -.inf", ":18:15: robot.limits.tilt_max: must be a finite number"},
      {"overflow", "gravity: 9.81", "gravity: 1e999", ":9:10: gravity: expected a number, got '1e999'"},
      {"short_vec3", "base_torque: [4.0, 4.0, 2.0]", "base_torque: [4.0, 4.0]",
       ":19:18: robot.limits.base_torque: expected 3 numbers, got 2"},
  };
  std::vector<Case> cases;
  for (const Variant& v : variants) {
    const std::string path = scene_variant("schema_" + v.name + ".yaml", v.from, v.to);
    cases.push_back({v.name, "check-scene " + path, "", false, {path + v.mention}});
  }
  // Not a map at the top.
  const std::string list = write_file("schema_list.yaml", "- 1\n- 2\n");
  cases.push_back({"list", "check-scene " + list, "", false, {list + ":1:1: expected a map (key: value), got a list"}});
  const std::string scalar = write_file("schema_scalar.yaml", "just a string\n");
  cases.push_back({"scalar", "check-scene " + scalar, "", false, {scalar + ":1:1: expected a map (key: value)"}});
  const std::string empty_map = write_file("schema_empty_map.yaml", "{}\n");
  cases.push_back({"empty_map", "check-scene " + empty_map, "", false, {empty_map + ":1:1: name: required field is missing"}});
  expect_all_rejected(cases);
}

// =============================================================================================
// Mesh files named by a scene (obstacles of type mesh): check-scene and waypoints load them

std::string scene_with_mesh(const std::string& name, const std::string& mesh_path) {
  return scene_variant(name, "  obstacles:\n",
                       "  obstacles:\n    - {type: mesh, file: " + mesh_path + ", xyz: [-4, -4, 1]}\n");
}

TEST(MeshFileBadInput, NonexistentMeshIsNamedWithTheScenesField) {
  const std::string mesh = missing_file("no_such_mesh.stl");
  const std::string path = scene_with_mesh("mesh_missing.yaml", mesh);
  const std::vector<std::string> mentions = {path + ":42:26: world.obstacles[0].file: cannot read the mesh file '"};
  const std::string out = fresh_out("mesh_missing_waypoints.csv");
  expect_all_rejected({{"check-scene", "check-scene " + path, "", false, mentions},
                       {"waypoints", "waypoints " + path + " --out " + out, out, false, mentions}});
}

TEST(MeshFileBadInput, WaypointsRejectsAnUnreadableMeshNamingIt) {
  const std::string dir = make_directory("mesh_dir.stl");
  const std::string empty = write_file("mesh_empty.stl", "");
  const std::string junk = write_file("mesh_garbage.stl", garbage(3, 2000));
  std::vector<Case> cases;
  for (const auto& [tag, mesh] : {std::pair<std::string, std::string>{"dir", dir}, {"empty", empty}, {"garbage", junk}}) {
    const std::string path = scene_with_mesh("mesh_" + tag + ".yaml", mesh);
    const std::string out = fresh_out("mesh_" + tag + "_waypoints.csv");
    // A directory is refused when the scene is read, the others when the mesh is parsed: either
    // way the scene file, the field and the mesh are named.
    cases.push_back({mesh, "waypoints " + path + " --out " + out, out, false, {path, "world.obstacles[0].file: ", mesh}});
  }
  const std::string nan_mesh = write_file("mesh_nan.stl",
                                          "solid x\nfacet normal 0 0 1\nouter loop\nvertex nan 0 0\nvertex 1 0 0\n"
                                          "vertex 0 1 0\nendloop\nendfacet\nendsolid x\n");
  const std::string out = fresh_out("mesh_nan_waypoints.csv");
  cases.push_back({"nan vertex", "waypoints " + scene_with_mesh("mesh_nan.yaml", nan_mesh) + " --out " + out, out, false,
                   {nan_mesh + ": the mesh has a non-finite vertex"}});
  expect_all_rejected(cases);
}

// (Once a bug, fixed: the mesh path was cut to 40 characters.)
TEST(MeshFileBadInput, NonexistentMeshIsNamedInFull) {
  const std::string mesh = missing_file("no_such_mesh_with_a_long_name.stl");
  const std::string path = scene_with_mesh("mesh_missing_long.yaml", mesh);
  expect_all_rejected({{"check-scene", "check-scene " + path, "", false, {mesh}}});
}

// (Once a bug, fixed: check-scene accepted a mesh that is a directory, empty or garbage, and
// waypoints named neither the scene nor the field.)
TEST(MeshFileBadInput, CheckSceneRejectsAnUnreadableMeshNamingTheField) {
  const std::string dir = make_directory("mesh2_dir.stl");
  const std::string empty = write_file("mesh2_empty.stl", "");
  const std::string junk = write_file("mesh2_garbage.stl", garbage(3, 2000));
  std::vector<Case> cases;
  for (const auto& [tag, mesh] : {std::pair<std::string, std::string>{"dir", dir}, {"empty", empty}, {"garbage", junk}}) {
    const std::string path = scene_with_mesh("mesh2_" + tag + ".yaml", mesh);
    const std::string out = fresh_out("mesh2_" + tag + "_waypoints.csv");
    const std::vector<std::string> mentions = {path, "world.obstacles[0].file: ", mesh};
    cases.push_back({"check-scene " + mesh, "check-scene " + path, "", false, mentions});
    cases.push_back({"waypoints " + mesh, "waypoints " + path + " --out " + out, out, false, mentions});
  }
  expect_all_rejected(cases);
}

// =============================================================================================
// CSV files: simulate --inputs, flatmap FLAT, track --trajectory

TEST(CsvFileBadInput, NonexistentFile) {
  const std::string path = missing_file("no_such.csv");
  expect_all_rejected(csv_readers(path, {path + ": cannot open the file"}, "csv_missing"));
}

TEST(CsvFileBadInput, DirectoryInsteadOfAFileIsRejectedNamingIt) {
  const std::string path = make_directory("csv_dir.csv");
  expect_all_rejected(csv_readers(path, {path + ": "}, "csv_dir"));
}

// (Once a bug, found by this test and fixed:) a directory given as a CSV file is reported as "DIR: empty file (expected a header row)"
// (exit 2, but the problem is misstated; the scene loader says "is a directory").
// Repro: mkdir /tmp/d.csv; amflat flatmap scenes/paper_delivery.yaml /tmp/d.csv --out /tmp/o.csv
//   -> "error: /tmp/d.csv: empty file (expected a header row)"; likewise simulate --inputs /tmp/d.csv
//   and track --trajectory /tmp/d.csv.
TEST(CsvFileBadInput, DirectoryInsteadOfAFileIsCalledADirectory) {
  const std::string path = make_directory("csv_dir2.csv");
  expect_all_rejected(csv_readers(path, {path + ": is a directory"}, "csv_dir2"));
}

TEST(CsvFileBadInput, UnreadableFile) {
  const std::string inputs = unreadable_copy("csv_unreadable_inputs.csv", scene("inputs/paper_delivery_arm_swing.csv"));
  const std::string flat = unreadable_copy("csv_unreadable_flat.csv", scene("flat/paper_delivery_move.csv"));
  if (inputs.empty() || flat.empty()) GTEST_SKIP() << "this process can read a mode-000 file (root): nothing to test";
  expect_all_rejected(csv_readers(inputs, {inputs + ": cannot open the file"}, flat,
                                  {flat + ": cannot open the file"}, "csv_unreadable"));
}

TEST(CsvFileBadInput, EmptyFile) {
  const std::string empty = write_file("csv_empty.csv", "");
  const std::string comments = write_file("csv_comments.csv", "# only a comment\n\n   \n");
  expect_all_rejected(csv_readers(empty, {empty + ": empty file (expected a header row)"}, "csv_empty") +
                      csv_readers(comments, {comments + ": empty file (expected a header row)"}, "csv_comments"));
}

TEST(CsvFileBadInput, HeaderOnly) {
  const std::string inputs = base_inputs().keep_rows(0).write("csv_header_only_inputs.csv");
  const std::string flat = base_flat().keep_rows(0).write("csv_header_only_flat.csv");
  expect_all_rejected(csv_readers(inputs, {inputs + ": no input rows"}, flat, {flat + ": no samples"}, "csv_header_only"));
}

TEST(CsvFileBadInput, BinaryGarbage) {
  const std::string path = write_file("csv_garbage.csv", garbage(4, 4096));
  expect_all_rejected(csv_readers(path, {path + ":"}, "csv_garbage"));
  // Garbage after a valid header: the first bad row is named.
  const std::string inputs = write_file("csv_garbage_rows_inputs.csv", base_inputs().keep_rows(1).text() + garbage(5, 2000));
  const std::string flat = write_file("csv_garbage_rows_flat.csv", base_flat().keep_rows(1).text() + garbage(5, 2000));
  expect_all_rejected(csv_readers(inputs, {inputs + ":3:"}, flat, {flat + ":3:"}, "csv_garbage_rows"));
}

TEST(CsvFileBadInput, HugeLine) {
  // A row of 300000 cells, and a file of one 1 MB line: named, without blowing up.
  CsvText inputs = base_inputs(), flat = base_flat();
  for (int i = 0; i < 300000; ++i) inputs.rows[1].push_back("0"), flat.rows[1].push_back("0");
  const std::string wide_inputs = inputs.write("csv_wide_inputs.csv"), wide_flat = flat.write("csv_wide_flat.csv");
  const std::string one_line = write_file("csv_one_line.csv", std::string(1 << 20, 'x'));
  expect_all_rejected(csv_readers(wide_inputs, {wide_inputs + ":3: row has 300007 cells, header has 7"}, wide_flat,
                                  {wide_flat + ":3: row has 300026 cells, header has 26"}, "csv_wide") +
                      csv_readers(one_line, {one_line + ":1: missing column 't'"}, "csv_one_line"));
}

TEST(CsvFileBadInput, HugeNumberCell) {
  // 1 MB of digits: not a finite double.
  const std::string digits(1 << 20, '7');
  const std::string inputs = base_inputs().set(1, "thrust", digits).write("csv_digits_inputs.csv");
  const std::string flat = base_flat().set(1, "cx", digits).write("csv_digits_flat.csv");
  expect_all_rejected(csv_readers(inputs, {inputs + ":3: column 'thrust': expected a finite number"}, flat,
                                  {flat + ":3: column 'cx': expected a finite number"}, "csv_digits"));
}

// BUG (minor): the CSV reader quotes a bad cell in full: a 2 MB cell gives a 2 MB error message
// (the scene loader shortens quoted values to 40 characters and "...").
// Repro: python3 -c "print('t,thrust,tau_x,tau_y,tau_z,tau1,tau2\n0,' + '7'*2000000 + ',0,0,0,0,0')" > /tmp/big.csv;
//   amflat simulate scenes/paper_delivery.yaml --inputs /tmp/big.csv --duration 1 --out /tmp/o.csv 2>&1 | wc -c
//   -> 2000087
TEST(CsvFileBadInput, HugeCellIsQuotedShort) {
  const std::string digits(2 << 20, '7');
  const std::string inputs = base_inputs().set(1, "thrust", digits).write("csv_digits2_inputs.csv");
  const std::string flat = base_flat().set(1, "cx", digits).write("csv_digits2_flat.csv");
  const auto outcomes = expect_all_rejected(csv_readers(inputs, {inputs + ":3:"}, flat, {flat + ":3:"}, "csv_digits2"));
  for (const Outcome& o : outcomes) EXPECT_LT(o.output.size(), 10000u);
}

TEST(CsvFileBadInput, NonFiniteEmptyAndNonNumericCells) {
  std::vector<Case> cases;
  for (const std::string bad : {"nan", "-inf", "infinity", "", "abc", "1.5.2", "2,5x", "1e999"}) {
    const std::string tag = "cell_" + std::to_string(cases.size());
    const std::string inputs = base_inputs().set(2, "tau_x", bad).write(tag + "_inputs.csv");
    const std::string flat = base_flat().set(2, "d2cz", bad).write(tag + "_flat.csv");
    // "2,5x" splits into two cells: the row is one cell too long.
    const bool split = bad.find(',') != std::string::npos;
    const std::string inputs_problem = split ? "row has 8 cells, header has 7" : "column 'tau_x': expected a finite number, got '" + bad + "'";
    const std::string flat_problem = split ? "row has 27 cells, header has 26" : "column 'd2cz': expected a finite number, got '" + bad + "'";
    for (Case c : csv_readers(inputs, {inputs + ":4: " + inputs_problem}, flat, {flat + ":4: " + flat_problem}, tag)) {
      c.label += " [" + bad + "]";
      cases.push_back(c);
    }
  }
  expect_all_rejected(cases);
}

TEST(CsvFileBadInput, NonFiniteTimeAndPayload) {
  const std::string inputs_t = base_inputs().set(1, "t", "nan").write("csv_t_nan_inputs.csv");
  const std::string flat_t = base_flat().set(1, "t", "inf").write("csv_t_inf_flat.csv");
  const std::string inputs_p = base_inputs().add_column("payload", "0").set(3, "payload", "-0.5").write("csv_pay_inputs.csv");
  const std::string flat_p = base_flat().set(3, "payload", "-0.5").write("csv_pay_flat.csv");
  expect_all_rejected(
      csv_readers(inputs_t, {inputs_t + ":3: column 't': expected a finite number, got 'nan'"}, flat_t,
                  {flat_t + ":3: column 't': expected a finite number, got 'inf'"}, "csv_t") +
      csv_readers(inputs_p, {inputs_p + ":5: column 'payload': must be >= 0 kg"}, flat_p,
                  {flat_p + ":5: column 'payload': must be >= 0 kg"}, "csv_pay"));
}

TEST(CsvFileBadInput, RowsOfTheWrongLength) {
  CsvText short_inputs = base_inputs(), long_inputs = base_inputs(), short_flat = base_flat(), long_flat = base_flat();
  short_inputs.rows[2].pop_back();
  long_inputs.rows[2].push_back("1");
  short_flat.rows[5].pop_back();
  long_flat.rows[5].push_back("1");
  const std::string si = short_inputs.write("csv_short_inputs.csv"), li = long_inputs.write("csv_long_inputs.csv");
  const std::string sf = short_flat.write("csv_short_flat.csv"), lf = long_flat.write("csv_long_flat.csv");
  expect_all_rejected(csv_readers(si, {si + ":4: row has 6 cells, header has 7"}, sf,
                                  {sf + ":7: row has 25 cells, header has 26"}, "csv_short") +
                      csv_readers(li, {li + ":4: row has 8 cells, header has 7"}, lf,
                                  {lf + ":7: row has 27 cells, header has 26"}, "csv_long"));
}

TEST(CsvFileBadInput, BadHeaders) {
  const std::string dup_inputs = base_inputs().rename_column("tau_z", "tau_x").write("csv_dup_inputs.csv");
  const std::string dup_flat = base_flat().rename_column("dcy", "dcx").write("csv_dup_flat.csv");
  CsvText blank_inputs = base_inputs(), blank_flat = base_flat();
  blank_inputs.header[3] = "";
  blank_flat.header[4] = "";
  const std::string bi = blank_inputs.write("csv_blank_inputs.csv"), bf = blank_flat.write("csv_blank_flat.csv");
  expect_all_rejected(csv_readers(dup_inputs, {dup_inputs + ":1: column 'tau_x' appears twice in the header"}, dup_flat,
                                  {dup_flat + ":1: column 'dcx' appears twice in the header"}, "csv_dup") +
                      csv_readers(bi, {bi + ":1: empty column name in header"}, bf,
                                  {bf + ":1: empty column name in header"}, "csv_blank"));
}

TEST(CsvFileBadInput, MissingColumns) {
  // (simulate's 'tau2' and flatmap's 'cz' are in test_cli.cpp.)
  const std::string inputs = base_inputs().drop_column("thrust").write("csv_missing_col_inputs.csv");
  const std::string flat = base_flat().drop_column("d2yaw").write("csv_missing_col_flat.csv");
  const std::string no_payload = base_flat().drop_column("payload").write("csv_missing_payload_flat.csv");
  const std::string no_t = base_inputs().drop_column("t").write("csv_missing_t_inputs.csv");
  expect_all_rejected(csv_readers(inputs, {inputs + ":1: missing column 'thrust'"}, flat,
                                  {flat + ":1: missing column 'd2yaw'"}, "csv_missing_col") +
                      csv_readers(no_t, {no_t + ":1: missing column 't'"}, no_payload,
                                  {no_payload + ":1: missing column 'payload'"}, "csv_missing_col2"));
}

TEST(CsvFileBadInput, AnExtraJointColumnInAFlatFile) {
  // Only one of q3, dq3, d2q3 (all three together are in test_cli.cpp).
  const std::string dq3 = base_flat().add_column("dq3", "0").write("csv_dq3_flat.csv");
  const std::string d2q3 = base_flat().add_column("d2q3", "0").write("csv_d2q3_flat.csv");
  const std::string more = "the file has more joints than the scene's arm (k = 2)";
  expect_all_rejected(csv_readers("", {}, dq3, {dq3 + ":1: column 'dq3': " + more}, "csv_dq3") +
                      csv_readers("", {}, d2q3, {d2q3 + ":1: column 'd2q3': " + more}, "csv_d2q3"));
}

// (Once a bug, found by this test and fixed:) simulate ignores torque columns beyond the scene's k: an inputs file with tau3 for the k = 2
// scene, or with tau1, tau2 for the k = 0 scene quad_k0.yaml, is accepted (exit 0) and the extra
// torques are silently dropped; flatmap and track refuse the same mismatch ("the file has more
// joints than the scene's arm (k = N)").
// Repro: amflat simulate scenes/quad_k0.yaml --inputs scenes/inputs/paper_delivery_arm_swing.csv
//   --duration 1 --out /tmp/o.csv  -> exit 0, "simulated 1.000 s ...", /tmp/o.csv written.
TEST(CsvFileBadInput, SimulateRefusesAnExtraJointColumn) {
  const std::string tau3 = base_inputs().add_column("tau3", "0.1").write("csv_tau3_inputs.csv");
  const std::string more = "more joints than the scene's arm";
  expect_all_rejected(
      csv_readers(tau3, {tau3 + ":1: column 'tau3'", more + " (k = 2)"}, "", {}, "csv_tau3") +
      csv_readers(scene("inputs/paper_delivery_arm_swing.csv"), {"column 'tau1'", more + " (k = 0)"}, "", {}, "csv_tau_k0",
                  scene("quad_k0.yaml")));
}

TEST(CsvFileBadInput, JointCountMismatchBetweenSceneAndCsv) {
  const std::string flat = scene("flat/paper_delivery_move.csv"), inputs = scene("inputs/paper_delivery_arm_swing.csv");
  // The k = 2 files for the k = 0 quadrotor and the k = 3 arm.
  expect_all_rejected(csv_readers("", {}, flat,
                                  {flat + ":1: column 'q1': the file has more joints than the scene's arm (k = 0)"},
                                  "csv_k0", scene("quad_k0.yaml")) +
                      csv_readers(inputs, {inputs + ":1: missing column 'tau3'"}, flat, {flat + ":1: missing column 'q3'"},
                                  "csv_k3", scene("arm3_nonplanar.yaml")));
}

TEST(CsvFileBadInput, TimesThatDoNotIncrease) {
  const std::string increase = "column 't': times must increase by at least 1e-9 s from row to row";
  const std::string spaced = "column 't': samples must be spaced by more than 0 and at most 0.01 s";
  const std::string not_after = "column 't': times must increase";
  const CsvText inputs = base_inputs(), flat = base_flat();
  const std::string repeated_i = CsvText(inputs).set(2, "t", inputs.rows[1][0]).write("csv_t_repeat_inputs.csv");
  const std::string back_i = CsvText(inputs).set(3, "t", "0.1").write("csv_t_back_inputs.csv");
  const std::string tiny_i = CsvText(inputs).set(2, "t", "0.2000000000001").write("csv_t_tiny_inputs.csv");
  const std::string repeated_f = CsvText(flat).set(4, "t", flat.rows[3][0]).write("csv_t_repeat_flat.csv");
  const std::string back_f = CsvText(flat).set(4, "t", "0.01").write("csv_t_back_flat.csv");
  const std::string gap_f = CsvText(flat).set(4, "t", "0.05").write("csv_t_gap_flat.csv");
  expect_all_rejected(csv_readers(repeated_i, {repeated_i + ":4: " + increase}, repeated_f,
                                  {repeated_f + ":6: " + not_after}, "csv_t_repeat") +
                      csv_readers(back_i, {back_i + ":5: " + increase}, back_f, {back_f + ":6: " + not_after}, "csv_t_back") +
                      csv_readers(tiny_i, {tiny_i + ":4: " + increase}, gap_f, {gap_f + ":6: " + spaced}, "csv_t_gap"));
}

TEST(CsvFileBadInput, TimeThatIsNotUniformOrDoesNotStartAtZero) {
  // Input rows may be spaced freely (they are held), but must start at t = 0; flat samples must
  // be uniform (flatmap's uneven case is in test_cli.cpp: here track, and a first-gap change).
  const std::string late = base_inputs().set(0, "t", "0.1").write("csv_t_late_inputs.csv");
  const std::string uneven = base_flat().set(4, "t", "0.036").write("csv_t_uneven_flat.csv");
  const std::string uniform = "column 't': samples must be uniformly spaced (this one by 0.006 s, the grid by 0.01 s)";
  expect_all_rejected(csv_readers(late, {late + ":2: column 't': the first row must be at t = 0"}, uneven,
                                  {uneven + ":6: " + uniform}, "csv_t_uneven"));
}

TEST(CsvFileBadInput, ASingleSampleIsTooShortToTrack) {
  const std::string one = base_flat().keep_rows(1).write("csv_single_flat.csv");
  const std::string dir = fresh_out("csv_single_track");
  expect_all_rejected({{"track --trajectory", "track " + kScene + " --trajectory " + one + " --out " + dir, dir, true,
                        {one + ": a flat-output trajectory needs at least 2 samples"}}});
}

TEST(CsvFileBadInput, ASingleRowIsValidForSimulateAndFlatmap) {
  // Not bad input: one input row is a constant schedule, one flat sample maps to one state. The
  // output must then be complete and finite.
  const std::string inputs = base_inputs().keep_rows(1).write("csv_single_inputs.csv");
  const std::string flat = base_flat().keep_rows(1).write("csv_single_flat2.csv");
  const std::string sim_out = fresh_out("csv_single_simulate.csv"), flat_out = fresh_out("csv_single_flatmap.csv");
  const auto outcomes = run_batch({"simulate " + kScene + " --inputs " + inputs + " --duration 0.1 --out " + sim_out,
                                   "flatmap " + kScene + " " + flat + " --out " + flat_out});
  for (const Outcome& o : outcomes) {
    EXPECT_EQ(o.signal, 0);
    EXPECT_EQ(o.exit_code, 0) << o.output;
  }
  for (const auto& [out, lines] : {std::pair<std::string, long>{sim_out, 12}, {flat_out, 2}}) {
    const std::string text = read_text(out);
    EXPECT_EQ(temporary_files_of(out), "");
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), lines) << out << ": header + rows";
    const std::string rows = text.substr(std::min(text.size(), text.find('\n') + 1));
    EXPECT_EQ(rows.find("nan"), std::string::npos) << out;
    EXPECT_EQ(rows.find("inf"), std::string::npos) << out;
  }
}

// =============================================================================================
// Options and output paths

TEST(SimulateBadOptions, NonPositiveAndNonFiniteStepsAndDurations) {
  std::vector<Case> cases;
  const std::vector<std::pair<std::string, std::string>> options = {
      {"--duration 0", "duration must be > 0 s"},
      {"--duration inf", "duration must be > 0 s"},
      {"--duration -inf", "duration must be > 0 s"},
      {"--duration 1 --dt 0", "dt must be >= 1e-6 s"},
      {"--duration 1 --dt -0.001", "dt must be >= 1e-6 s"},
      {"--duration 1 --dt nan", "dt must be >= 1e-6 s"},
      {"--duration 1 --dt 1e-300 --output-dt 1e-300", "dt must be >= 1e-6 s"},
      {"--duration 1 --output-dt 0", "output dt must be a whole multiple of dt"},
      {"--duration 1 --output-dt -0.01", "output dt must be a whole multiple of dt"},
      {"--duration 1 --output-dt nan", "output dt"},
      {"--duration 1 --output-dt 0.02", "output dt must be <= 0.01 s"},
      {"--duration 1 --dt 1", "output dt must be a whole multiple of dt"},
      {"--duration abc", "--duration"},
      {"--duration 1 --dt", "--dt"},
  };
  for (const auto& [option, message] : options) {
    const std::string out = fresh_out("sim_opt_" + std::to_string(cases.size()) + ".csv");
    cases.push_back({option, "simulate " + kScene + " " + option + " --out " + out, out, false, {message}});
  }
  expect_all_rejected(cases);
}

TEST(SimulateBadOptions, AbsurdDurationsAreRefusedQuicklyWithinTheMemoryLimit) {
  std::vector<Case> cases;
  for (const std::string option : {"--duration 1e12", "--duration 1e308", "--duration 1e12 --dt 0.01 --output-dt 0.01"}) {
    const std::string out = fresh_out("sim_absurd_" + std::to_string(cases.size()) + ".csv");
    cases.push_back({option, "simulate " + kScene + " " + option + " --out " + out, out, false,
                     {"duration / output dt exceeds 2e6 samples"}});
  }
  for (const Outcome& o : expect_all_rejected(cases)) EXPECT_LT(o.seconds, 10.0);
}

// (Once a bug, found by this test and fixed:) the sample cap (1e7 output rows) is far above what fits: at the cap simulate reserves
// ~3.7 GB up front (RSS 3766660 kB measured), integrates for many minutes (killed after 7.5 min
// still running) and would write a ~6.7 GB file; under the 4 GB limit the run does not finish.
// Repro: sh -c 'ulimit -v 4000000; timeout 20 amflat simulate scenes/paper_delivery.yaml
//   --duration 100000 --dt 0.01 --out /tmp/o.csv'  -> exit 124 (timed out), nothing refused.
TEST(SimulateBadOptions, DurationAtTheSampleCapIsRefusedQuickly) {
  const std::string out = fresh_out("sim_cap.csv");
  const auto outcomes = expect_all_rejected(
      {{"--duration 100000 --dt 0.01", "simulate " + kScene + " --duration 100000 --dt 0.01 --out " + out, out, false,
        {"duration"}}});
  EXPECT_LT(outcomes[0].seconds, 10.0);
}

TEST(SimulateBadOptions, UnwritableOutputPaths) {
  const std::string dir = make_directory("sim_out_is_dir.csv");
  const std::string no_dir = path_for("no_such_dir/out.csv");
  const std::string under_file = write_file("sim_plain_file", "x") + "/out.csv";
  const std::vector<std::pair<std::string, std::string>> outs = {
      {no_dir, no_dir + ": cannot open file for writing"},
      {"/proc/x.csv", "/proc/x.csv: cannot open file for writing"},
      {under_file, under_file + ": cannot open file for writing"},
      {dir, dir + ": is a directory; amflat writes only regular files"},
  };
  std::vector<Case> cases;
  for (const auto& [out, message] : outs)
    cases.push_back({out, "simulate " + kScene + " --duration 0.1 --out " + out, out == dir ? "" : out, false, {message}});
  expect_all_rejected(cases);
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_EQ(temporary_files_of(dir), "");
}

TEST(FlatmapBadOptions, UnwritableOutputPaths) {
  const std::string flat = scene("flat/paper_delivery_move.csv");
  const std::string dir = make_directory("flatmap_out_is_dir.csv");
  const std::string no_dir = path_for("no_such_dir/flat_out.csv");
  const std::vector<std::pair<std::string, std::string>> outs = {
      {no_dir, no_dir + ": cannot open file for writing"},
      {"/proc/x.csv", "/proc/x.csv: cannot open file for writing"},
      {dir, dir + ": is a directory; amflat writes only regular files"},
  };
  std::vector<Case> cases;
  for (const auto& [out, message] : outs)
    cases.push_back({out, "flatmap " + kScene + " " + flat + " --out " + out, out == dir ? "" : out, false, {message}});
  cases.push_back({"no --out", "flatmap " + kScene + " " + flat, "", false, {"--out"}});
  cases.push_back({"no FLAT", "flatmap " + kScene + " --out " + fresh_out("flatmap_no_flat.csv"), "", false, {"FLAT"}});
  expect_all_rejected(cases);
  EXPECT_EQ(temporary_files_of(dir), "");
}

TEST(TrackBadOptions, NonPositiveNonFiniteAndAbsurdValues) {
  const std::vector<std::pair<std::string, std::string>> options = {
      {"--rate -1000", "control rate must be > 0 Hz"},
      {"--rate nan", "control rate must be > 0 Hz"},
      {"--rate inf", "control rate must be > 0 Hz"},
      {"--rate 1e12", "duration x control rate exceeds 2e6 updates"},
      {"--rate 50", "the control rate must be >= 100 Hz"},
      {"--hold -1", "hold time must be >= 0 s"},
      {"--hold nan", "hold time must be >= 0 s"},
      {"--hold inf", "hold time must be >= 0 s"},
      {"--hold 1e12", "duration x control rate exceeds 2e6 updates"},
      {"--hold 1e308", "duration x control rate exceeds 2e6 updates"},
      {"--substeps 0", "substeps must be in 1..1000"},
      {"--substeps -1", "substeps must be in 1..1000"},
      {"--substeps 1000000000", "substeps must be in 1..1000"},
      {"--output-dt 0", "--output-dt must be in (0, 0.01] s"},
      {"--output-dt -0.01", "--output-dt must be in (0, 0.01] s"},
      {"--output-dt nan", "--output-dt must be in (0, 0.01] s"},
      {"--output-dt 0.02", "--output-dt must be in (0, 0.01] s"},
      {"--tube-position 0", "--tube-position: must be a finite number in (0, 10] m"},
      {"--tube-position nan", "--tube-position: must be a finite number in (0, 10] m"},
      {"--tube-angle -0.01", "--tube-angle: must be a finite number in (0, 3.14159] rad"},
      {"--tube-angle 4", "--tube-angle: must be a finite number in (0, 3.14159] rad"},
      {"--mass-error -1", "mass error must be > -1"},
      {"--mass-error nan", "mass error must be > -1"},
      {"--noise-position -0.1", "noise levels must be >= 0"},
      {"--noise-attitude nan", "noise levels must be >= 0"},
      {"--noise-joint-rate inf", "noise levels must be >= 0"},
      {"--initial-offset nan,0,0,0,0,0", "--initial-offset: each value must be finite"},
      {"--epsilon 0", "--epsilon"},
      {"--epsilon -1", "--epsilon"},
      {"--thrust-ddot-max 0", "--thrust-ddot-max"},
      {"--seed -1", "--seed"},
      {"--substeps 2.5", "--substeps"},
      {"--input-hold soh", "--input-hold"},
  };
  std::vector<Case> cases;
  for (const auto& [option, message] : options) {
    const std::string dir = fresh_out("track_opt_" + std::to_string(cases.size()));
    cases.push_back({option, "track " + kScene + " " + option + " --out " + dir, dir, true, {message}});
  }
  for (const Outcome& o : expect_all_rejected(cases)) EXPECT_LT(o.seconds, 10.0);
}

TEST(TrackBadOptions, UnwritableOutputDirectories) {
  const std::string file = write_file("track_out_is_file", "x");
  const std::vector<std::pair<std::string, std::string>> outs = {
      {"/proc/x.csv", "/proc/x.csv"},
      {file + "/sub", file + "/sub"},
      {"/proc", "/proc/desired.csv: cannot open file for writing"},
  };
  std::vector<Case> cases;
  for (const auto& [out, message] : outs) cases.push_back({out, "track " + kScene + " --out " + out, "", false, {message}});
  expect_all_rejected(cases);
  EXPECT_EQ(read_text(file), "x");
  EXPECT_EQ(temporary_files_of("/proc/desired.csv"), "");
}

// (Once a bug, found by this test and fixed:) track writes desired.csv, tracking.csv, tracking.json and tracking.svg one by one; when a
// later one fails, the earlier ones stay in DIR although the run exits 2 ("no output on bad input").
// Repro 1: amflat track scenes/paper_delivery.yaml --initial-offset 1e300,0,0,0,0,0 --out /tmp/t
//   -> exit 2, "error: /tmp/t/tracking.csv: refusing to write a non-finite value in row 1", and
//   /tmp/t/desired.csv is left (the absurd offset is also not named as the problem);
//   same with --epsilon 1e-300.
// Repro 2: mkdir -p /tmp/t/tracking.json; amflat track scenes/paper_delivery.yaml --out /tmp/t
//   -> exit 2, "error: /tmp/t/tracking.json: cannot move the finished file into place (Is a
//   directory)", and /tmp/t/desired.csv, /tmp/t/tracking.csv are left.
TEST(TrackBadOptions, AFailedRunLeavesNoFilesInDir) {
  const std::string offset = fresh_out("track_partial_offset"), epsilon = fresh_out("track_partial_epsilon");
  expect_all_rejected(
      {{"--initial-offset 1e300", "track " + kScene + " --initial-offset 1e300,0,0,0,0,0 --out " + offset, offset, true,
        {"initial-offset"}},
       {"--epsilon 1e-300", "track " + kScene + " --epsilon 1e-300 --out " + epsilon, epsilon, true, {"epsilon"}}});
  const std::string blocked = fresh_out("track_partial_json");
  fs::create_directories(blocked + "/tracking.json");
  const Outcome r = run_limited("track " + kScene + " --out " + blocked);
  expect_rejected(r, {blocked + "/tracking.json"});
  EXPECT_FALSE(path_exists(blocked + "/desired.csv"));
  EXPECT_FALSE(path_exists(blocked + "/tracking.csv"));
}

TEST(WaypointsBadOptions, NonPositiveNonFiniteAndMalformedValues) {
  const std::vector<std::pair<std::string, std::string>> options = {
      {"--planner-time-limit -1", "--planner-time-limit"},
      {"--planner-time-limit nan", "--planner-time-limit: must be a finite number in (0, 3600] s, got 'nan'"},
      {"--time-limit inf", "--planner-time-limit"},  // the older spelling, named as plan names it
      {"--planner-iterations 0", "--planner-iterations: must be a whole number in [1, 100000000]"},
      {"--seed 0", "--seed"},
      {"--seed -5", "--seed"},
      {"--seed 1e30", "--seed"},
      {"--seed 99999999999999999999", "--seed"},
      {"--planner ''", "--planner"},
      {"--objective speed", "--objective"},
  };
  std::vector<Case> cases;
  for (const auto& [option, message] : options) {
    const std::string out = fresh_out("waypoints_opt_" + std::to_string(cases.size()) + ".csv");
    cases.push_back({option, "waypoints " + kScene + " " + option + " --out " + out, out, false, {message}});
  }
  expect_all_rejected(cases);
}

// (Once a bug, found by this test and fixed:) --time-limit has no upper bound. 1e300 s overflows inside the planner: the leg stops after
// a few ms and the message claims a search of 1e+300 s (exit 1, "no collision-free path found in
// 1e+300 s (rrtconnect stopped with: Approximate solution)"); 1e12 s on a scene without a path
// runs until killed.
// Repro: amflat waypoints scenes/blocked.yaml --time-limit 1e300 --out /tmp/w.csv  -> exit 1 in 0.01 s
//        timeout 20 amflat waypoints scenes/blocked.yaml --time-limit 1e12 --out /tmp/w.csv -> exit 124
TEST(WaypointsBadOptions, AbsurdTimeLimitsAreRefused) {
  std::vector<Case> cases;
  for (const std::string limit : {"1e300", "1e12"}) {
    const std::string out = fresh_out("waypoints_limit_" + limit + ".csv");
    cases.push_back({limit, "waypoints " + scene("blocked.yaml") + " --planner-time-limit " + limit + " --out " + out, out, false,
                     {"--planner-time-limit: must be a finite number in (0, 3600] s"}});
  }
  for (const Outcome& o : expect_all_rejected(cases)) EXPECT_LT(o.seconds, 10.0);
}

TEST(WaypointsBadOptions, UnwritableOutputPaths) {
  const std::string dir = make_directory("waypoints_out_is_dir.csv");
  const std::string no_dir = path_for("no_such_dir/waypoints.csv");
  const std::vector<std::pair<std::string, std::string>> outs = {
      {no_dir, no_dir + ": cannot open file for writing"},
      {"/proc/x.csv", "/proc/x.csv: cannot open file for writing"},
      {dir, dir + ": is a directory; amflat writes only regular files"},
  };
  std::vector<Case> cases;
  for (const auto& [out, message] : outs)
    cases.push_back({out, "waypoints " + kScene + " --out " + out, out == dir ? "" : out, false, {message}});
  expect_all_rejected(cases);
  EXPECT_EQ(temporary_files_of(dir), "");
}

TEST(CheckSceneBadOptions, MissingOrExtraArguments) {
  expect_all_rejected({{"no scene", "check-scene", "", false, {"SCENE"}},
                       {"two scenes", "check-scene " + kScene + " " + kScene, "", false, {kScene}},
                       {"unknown option", "check-scene " + kScene + " --colour red", "", false, {"--colour"}}});
}

// Runs that would take minutes are refused before they start, by their RK4 step count: an
// hour-long open-loop run at 1 ms, a microsecond step, a thousand substeps per control period
// (each of these ran for minutes).
TEST(SimulateBadOptions, RunsOfMoreThanTheStepCapAreRefusedBeforeTheyStart) {
  const std::string out = fresh_out("sim_steps.csv"), dir = fresh_out("track_steps");
  const auto outcomes = expect_all_rejected(
      {{"simulate 20000 s", "simulate " + kScene + " --duration 20000 --out " + out, out, false,
        {"duration / dt is 2e+07 RK4 steps, more than the 4e+06 one run may take"}},
       {"simulate dt 1e-6", "simulate " + kScene + " --dt 1e-6 --duration 200 --out " + out, out, false,
        {"duration / dt is 2e+08 RK4 steps"}},
       {"track 1000 substeps", "track " + kScene + " --substeps 1000 --out " + dir, dir, true,
        {"RK4 steps, more than the 4e+06 one run may take: fewer substeps"}}});
  for (const Outcome& o : outcomes) EXPECT_LT(o.seconds, 10.0);
}

// Inputs that are not text: /dev/zero (NUL bytes for ever: read until the machine ran out of
// time or memory) and a file with a NUL byte in it are refused at once, naming the offset.
TEST(CsvFileBadInput, BinaryFilesAndEndlessStreamsAreRefusedAtOnce) {
  std::string with_nul = "t,x\n0,1\n";
  with_nul += '\0';
  with_nul += "0.01,2\n";
  const std::string binary = write_file("binary.csv", with_nul);
  const std::string out = fresh_out("binary_out.csv");
  const auto outcomes = expect_all_rejected(
      {{"scene /dev/zero", "check-scene /dev/zero", "", false, {"/dev/zero:1:1: a NUL byte (offset 0): a binary file, not a scene file"}},
       {"verify /dev/zero", "verify " + kScene + " /dev/zero", "", false,
        {"/dev/zero:1:1: a NUL byte (offset 0): a binary file, not a CSV file"}},
       {"flatmap NUL", "flatmap " + kScene + " " + binary + " --out " + out, out, false,
        {binary + ":3:1: a NUL byte (offset 8): a binary file, not a CSV file"}}});
  for (const Outcome& o : outcomes) EXPECT_LT(o.seconds, 10.0);
}

}  // namespace
}  // namespace amflat
