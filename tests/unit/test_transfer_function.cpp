#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/render/auto_transfer_function.h"
#include "common/render/classification.h"
#include "common/render/invisible_volume.h"
#include "common/render/tf_presets.h"
#include "common/render/transfer_function.h"
#include "tests/support/volume_files.h"

using namespace vrc;

TEST_CASE("every preset parses, and the CT and MRI presets the README names exist") {
  for (const char* n : {"ct-bone", "ct-skin-bone", "ct-soft-tissue", "mri-brain", "mip-grey", "mri-mip-grey"}) {
    CAPTURE(n);
    const auto tf = load_transfer_function(n);
    CHECK(tf.name == n);
    CHECK(!tf.color.empty());
  }
  CHECK(load_transfer_function("mip-grey").blend == Blend::Mip);
}

TEST_CASE("piecewise-linear colour and opacity, clamped at the ends") {
  const auto tf = parse_transfer_function(nlohmann::json::parse(R"({"color": [[0, 0, 0, 0], [100, 1, 0.5, 0]],
      "opacity": [[10, 0], [20, 1], [30, 0]]})"),
                                          "test");
  CHECK(tf.color_at(50).r == doctest::Approx(0.5));
  CHECK(tf.color_at(-5).r == 0.0);
  CHECK(tf.color_at(1e9).g == doctest::Approx(0.5));
  CHECK(tf.opacity_at(15) == doctest::Approx(0.5));
  CHECK(tf.opacity_at(25) == doctest::Approx(0.5));
  CHECK(tf.opacity_at(5) == 0.0);
  CHECK(tf.unit_length == 1.0);
  const auto back = parse_transfer_function(to_json(tf), "round trip");
  CHECK(back.opacity_at(22) == doctest::Approx(tf.opacity_at(22)));
}

TEST_CASE("bad transfer functions give one clear error") {
  auto err = [](const char* text) {
    try {
      parse_transfer_function(nlohmann::json::parse(text), "tf.json");
    } catch (const TransferFunctionError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(err(R"({"opacity": [[0, 1]]})").find("missing \"color\"") != std::string::npos);
  CHECK(err(R"({"color": [[0,1,1,1]], "opacity": []})").find("at least one point") != std::string::npos);
  CHECK(err(R"({"color": [[0,1,1,1]], "opacity": [[0, 2]]})").find("[0, 1]") != std::string::npos);
  CHECK(err(R"({"color": [[5,1,1,1],[1,1,1,1]], "opacity": [[0, 1]]})").find("must not decrease") != std::string::npos);
  CHECK(err(R"({"color": [[0,1,1]], "opacity": [[0, 1]]})").find("[value, r, g, b]") != std::string::npos);
  CHECK(err(R"({"color": [[0,1,1,1]], "opacity": [[0, 1]], "blend": "sum"})").find("\"blend\"") != std::string::npos);
  CHECK(err(R"({"color": [[0,1,1,1]], "opacity": [[0, 1]], "unit_length": 0})").find("unit_length") !=
        std::string::npos);
  CHECK(err("[1, 2]").find("tf.json") == 0);
  CHECK_THROWS_WITH_AS(load_transfer_function("/no/such.json"), doctest::Contains("no such transfer-function file"),
                       TransferFunctionError);
}

TEST_CASE("opacity correction: exact powers, tiny steps, opacity near 1") {
  CHECK(corrected_opacity(0.5, 2.0, 1.0) == doctest::Approx(0.75));
  CHECK(corrected_opacity(0.5, 1.0, 1.0) == doctest::Approx(0.5));
  CHECK(corrected_opacity(0.0, 1.0, 1.0) == 0.0);
  CHECK(corrected_opacity(1.0, 1e-9, 1.0) == 1.0);
  CHECK(corrected_opacity(0.3, 0.0, 1.0) == 0.0);
  // A tiny step keeps full relative precision: alpha ~ -ln(1 - a) ds.
  const double ds = 1e-7;
  CHECK(corrected_opacity(0.3, ds, 1.0) / (-std::log(0.7) * ds) == doctest::Approx(1.0).epsilon(1e-6));
  const double near1 = corrected_opacity(1.0 - 1e-15, 0.5, 1.0);
  CHECK(std::isfinite(near1));
  CHECK(near1 > 0.99999);
}

TEST_CASE("the classification table knows which value ranges are transparent") {
  const auto tf = load_transfer_function("ct-bone");
  const ClassificationTable t(tf, 0.5);
  CHECK(t.transparent(-1024, 100));
  CHECK_FALSE(t.transparent(-1024, 400));
  CHECK_FALSE(t.transparent(500, 500));
  CHECK(t.lookup(t.coord(-500)).alpha == 0.0f);
  CHECK(t.lookup(t.coord(1500)).alpha == doctest::Approx(corrected_opacity(0.9, 0.5, 1.0)).epsilon(1e-3));
}

TEST_CASE("below clear_below() every coordinate classifies to opacity 0, and just above it one does not") {
  std::vector<TransferFunction> tfs;
  for (const std::string& name : preset_names()) tfs.push_back(load_transfer_function(name));
  // The first opaque entry inside the table, and at its entry 0.
  tfs.push_back(parse_transfer_function(
      nlohmann::json::parse(R"({"color": [[0, 1, 1, 1]], "opacity": [[0, 0], [100, 0], [100.5, 0.5], [200, 1]]})"),
      "mid-table"));
  tfs.push_back(parse_transfer_function(
      nlohmann::json::parse(R"({"color": [[0, 1, 1, 1]], "opacity": [[0, 0.2], [200, 1]]})"), "opaque from the start"));
  for (const TransferFunction& tf : tfs) {
    const ClassificationTable t(tf, 0.5);
    const float below = t.clear_below();
    CAPTURE(below);
    if (below == -std::numeric_limits<float>::infinity()) {
      CHECK(t.alpha(-1.0f) > 0.0f);  // entry 0 is opaque: nothing may be dropped
      continue;
    }
    REQUIRE(below >= 0.0f);
    for (float c = -8.0f; c < below; c += 1.0f / 64) CHECK(t.alpha(c) == 0.0f);
    CHECK(t.alpha(std::nextafter(below, -1.0f)) == 0.0f);
    if (below < ClassificationTable::kEntries - 1) CHECK(t.alpha(below + 1.5f) > 0.0f);  // the next entry is opaque
  }
}

TEST_CASE("a transfer function that hides all but a sliver of the volume is warned of, with its values") {
  CHECK(vrc::invisible_volume_warning(98, 100, {0, 255}).empty());
  const std::string all_but = vrc::invisible_volume_warning(99, 100, {-1024, 3071});
  CHECK(all_but.find("leaves 99 of the volume's 100 bricks transparent: its values run from -1024 to 3071") !=
        std::string::npos);
  CHECK(vrc::invisible_volume_warning(100, 100, {0, 1}).find("all of them") != std::string::npos);
  CHECK(vrc::invisible_volume_warning(0, 0, {}).empty());
}

TEST_CASE("a window and level move and stretch the control points, keeping their opacities and order") {
  const vrc::TransferFunction bone = vrc::load_transfer_function("ct-bone");  // 150 .. 3000
  const vrc::TransferFunction w = vrc::windowed(bone, 570, 485);              // to 200 .. 770
  CHECK(w.domain_lo() == doctest::Approx(200));
  CHECK(w.domain_hi() == doctest::Approx(770));
  REQUIRE(w.opacity.size() == bone.opacity.size());
  for (std::size_t i = 0; i < w.opacity.size(); ++i) {
    CHECK(w.opacity[i].alpha == bone.opacity[i].alpha);
    CHECK(w.opacity[i].value == doctest::Approx(200 + (bone.opacity[i].value - 150) * 570.0 / 2850.0));
  }
  CHECK(w.opacity_at(485) == doctest::Approx(bone.opacity_at(1575)));
  CHECK_THROWS_AS(vrc::windowed(bone, 0, 100), vrc::TransferFunctionError);
  CHECK_THROWS_AS(vrc::windowed(bone, 100, std::numeric_limits<double>::infinity()), vrc::TransferFunctionError);
}

TEST_CASE(
    "auto transfer function: ct-bone for values in HU, else mri-brain over the 1st-99th percentile above the "
    "background") {
  vrc::Volume v;
  v.dims = {100, 10, 1};
  v.type = vrc::ScalarType::UInt16;
  v.voxels.resize(1000 * sizeof(std::uint16_t));
  auto* p = reinterpret_cast<std::uint16_t*>(v.voxels.data());
  // Half background (0), half 1..500 evenly: the percentiles of the latter.
  for (int i = 0; i < 1000; ++i) p[i] = i < 500 ? 0 : static_cast<std::uint16_t>(i - 499);
  const vrc::IntensityStats s = vrc::intensity_stats(v);
  CHECK(s.min == 0);
  CHECK(s.max == 500);
  CHECK(s.p01 == doctest::Approx(5).epsilon(0.05));
  CHECK(s.p99 == doctest::Approx(495).epsilon(0.01));
  const vrc::AutoTransferFunction mri = vrc::auto_transfer_function(s);
  CHECK(mri.tf.domain_lo() == doctest::Approx(s.p01));
  CHECK(mri.tf.domain_hi() == doctest::Approx(s.p99));
  CHECK(mri.why.find("mri-brain over") == 0);
  // Air at -1000: a CT.
  const vrc::AutoTransferFunction ct = vrc::auto_transfer_function({-1000, 2000, -900, 1500, ""});
  CHECK(ct.tf.name == "ct-bone");
  CHECK(ct.why.find("Hounsfield") != std::string::npos);
  // Nothing above the background: mri-brain as it is.
  CHECK(vrc::auto_transfer_function({0, 0, 0, 0, ""}).tf.name == "mri-brain");
}

namespace {
// A transfer-function file of `text` in `dir`; its path.
std::string write_tf(const vrc::test::TempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.file(name);
  vrc::test::write_file(path, text);
  return path;
}
}  // namespace

TEST_CASE("a ParaView colour map with opacity (Save as preset) loads as a transfer function") {
  const vrc::test::TempDir dir;
  const auto write = [&](const std::string& name, const std::string& text) { return write_tf(dir, name, text); };
  // As ParaView 5 writes it: a list of presets, extra keys included.
  const std::string good = write("bone.json", R"([{
    "ColorSpace": "RGB", "Name": "CT-Bone-ish", "NanColor": [1, 0, 0],
    "RGBPoints": [-1000, 0, 0, 0, 200, 0.9, 0.8, 0.7, 3000, 1, 1, 1],
    "Points": [-1000, 0, 0.5, 0, 200, 0, 0.5, 0, 1000, 0.8, 0.5, 0]
  }])");
  const vrc::TransferFunction tf = vrc::load_transfer_function(good);
  CHECK(tf.name == "CT-Bone-ish");
  REQUIRE(tf.color.size() == 3);
  CHECK(tf.color[1].value == 200);
  CHECK(tf.color[1].rgb == glm::dvec3(0.9, 0.8, 0.7));
  REQUIRE(tf.opacity.size() == 3);
  CHECK(tf.opacity[2].value == 1000);
  CHECK(tf.opacity[2].alpha == doctest::Approx(0.8));
  CHECK(tf.opacity_at(600) == doctest::Approx(0.4));
  CHECK_THROWS_WITH_AS(
      vrc::load_transfer_function(write("nopoints.json", R"([{"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]}])")),
      doctest::Contains("has no opacity"), vrc::TransferFunctionError);
  CHECK_THROWS_WITH_AS(
      vrc::load_transfer_function(
          write("curved.json", R"([{"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 0.3, 0, 1, 1, 0.5, 0]}])")),
      doctest::Contains("opacity point 0 has midpoint 0.3"), vrc::TransferFunctionError);
  CHECK_THROWS_WITH_AS(
      vrc::load_transfer_function(write("odd.json", R"([{"RGBPoints": [0, 0, 0], "Points": [0, 0, 0.5, 0]}])")),
      doctest::Contains("value, r, g, b"), vrc::TransferFunctionError);
}

TEST_CASE("a 3D Slicer volume property (.vp) loads as a transfer function") {
  const vrc::test::TempDir dir;
  const auto write = [&](const std::string& name, const std::string& text) { return write_tf(dir, name, text); };
  // The layout of Slicer's CT presets: interpolation, shade, ambient, diffuse, specular, power, then the curves.
  const std::string good = write("CT-Bone.vp",
                                 "1\n1\n0.1\n0.9\n0.2\n10\n"
                                 "8 -3024 0 -16.4458 0 641.385 0.715686 3071 0.705882\n"
                                 "4 0 1 255 1\n"
                                 "16 -3024 0 0 0 -16.4458 0.729412 0.254902 0.301961 641.385 0.905882 0.815686 "
                                 "0.552941 3071 1 1 1\n");
  const vrc::TransferFunction tf = vrc::load_transfer_function(good);
  CHECK(tf.name == "CT-Bone");
  REQUIRE(tf.opacity.size() == 4);
  CHECK(tf.opacity[2].value == doctest::Approx(641.385));
  CHECK(tf.opacity[2].alpha == doctest::Approx(0.715686));
  REQUIRE(tf.color.size() == 4);
  CHECK(tf.color[1].rgb == glm::dvec3(0.729412, 0.254902, 0.301961));
  const auto bad = [&](const std::string& text, const char* phrase) {
    CHECK_THROWS_WITH_AS(vrc::load_transfer_function(write("bad.vp", text)), doctest::Contains(phrase),
                         vrc::TransferFunctionError);
  };
  bad("0\n1\n0.1\n0.9\n0.2\n10\n4 0 0 1 1\n4 0 1 255 1\n8 0 0 0 0 1 1 1 1\n", "nearest-neighbour");
  bad("1\n1\n0.1\n0.9\n0.2\n10\n4 0 0 1 1\n4 0 0 255 1\n8 0 0 0 0 1 1 1 1\n", "gradient opacity other than 1");
  bad("1\n1\n0.1\n0.9\n0.2\n10\n6 0 0 1 1\n4 0 1 255 1\n8 0 0 0 0 1 1 1 1\n", "says 6 numbers and holds 4");
  bad("1\n1\n0.1\n", "has 9 lines, this one 3");
}
