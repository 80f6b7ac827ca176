// Lab data sets: the JSON and CSV formats, their errors, and the converter of the paper's data.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "gap/lab_data.hpp"

using namespace dem::gap;

namespace {

std::filesystem::path writeFile(const std::string& name, const std::string& text) {
  auto dir = std::filesystem::temp_directory_path() / "seedlab-gap-labdata-test";
  std::filesystem::create_directories(dir);
  auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

}  // namespace

TEST_CASE("lab data JSON: replicates give mean, sample SD and n; summaries are kept", "[gap]") {
  auto p = writeFile("ok.json", R"({"format": "seedlab-lab-data/1", "name": "notebook", "default_cv": 0.1,
    "observations": [
      {"rig": "drop_tower", "seed": "soybean", "quantity": "restitution", "unit": "1", "values": [0.18, 0.20, 0.22]},
      {"rig": "ramp_45", "seed": "soybean", "quantity": "distance", "unit": "mm", "mean": 29.0, "sd": 3.0, "n": 7},
      {"rig": "tilting_box", "seed": "soybean", "quantity": "static_friction", "unit": "1", "mean": 0.416, "n": 5}]})");
  auto d = loadLabData(p);
  REQUIRE(d.has_value());
  REQUIRE(d->obs.size() == 3);
  CHECK(d->obs[0].mean == Approx(0.20));
  CHECK(d->obs[0].sd == Approx(0.02));  // sample SD of 0.18, 0.20, 0.22
  CHECK(d->obs[0].n == 3);
  CHECK_FALSE(d->obs[0].sdAssumed);
  CHECK(d->obs[1].sd == 3.0);
  CHECK(d->obs[1].n == 7);
  // No SD stated: the default CV is applied and flagged.
  CHECK(d->obs[2].sd == Approx(0.0416));
  CHECK(d->obs[2].sdAssumed);
  // Round trip through the file format.
  auto p2 = p.parent_path() / "roundtrip.json";
  REQUIRE(saveLabData(*d, p2).has_value());
  auto d2 = loadLabData(p2);
  REQUIRE(d2.has_value());
  CHECK(d2->obs[2].sd == Approx(0.0416));
  CHECK(d2->obs[2].sdAssumed);
  CHECK(d2->obs[0].values == d->obs[0].values);
}

TEST_CASE("lab data CSV: replicate rows are pooled; mean,sd,n rows are read", "[gap]") {
  auto p = writeFile("ok.csv",
                     "# a notebook page\nrig,seed,condition,quantity,unit,value\n"
                     "drop_tower,soybean,,restitution,1,0.19\n"
                     "drop_tower,soybean,,restitution,1,0.21\n"
                     "drop_tower,red_bean,,restitution,1,0.14\n");
  auto d = loadLabData(p);
  REQUIRE(d.has_value());
  REQUIRE(d->obs.size() == 2);
  CHECK(d->obs[0].n == 2);
  CHECK(d->obs[0].mean == Approx(0.20));
  CHECK(d->obs[0].sd == Approx(std::sqrt(0.0002)));
  CHECK(d->obs[1].sdAssumed);
  auto w = writeFile("wide.csv", "rig,seed,condition,quantity,unit,value1,value2,value3\n"
                                 "ramp_45,kidney_bean,,distance,mm,12,13,14.3\n");
  auto wd = loadLabData(w);
  REQUIRE(wd.has_value());
  CHECK(wd->obs[0].n == 3);
  CHECK(wd->obs[0].mean == Approx(13.1));
  auto q = writeFile("summary.csv", "rig,seed,condition,quantity,unit,mean,sd,n\n"
                                    "direct_shear,soil,normal_load=100kPa,peak_shear_stress,kPa,42.6,2.1,3\n");
  auto e = loadLabData(q);
  REQUIRE(e.has_value());
  CHECK(e->obs[0].mean == 42.6);
  CHECK(e->obs[0].sd == 2.1);
  CHECK(e->obs[0].n == 3);
  CHECK(e->obs[0].q.condition == "normal_load=100kPa");
}

TEST_CASE("lab data errors: one clear message naming the file and the field", "[gap]") {
  SECTION("missing field") {
    auto p = writeFile("missing.json", R"({"observations": [{"rig": "drop_tower", "seed": "soybean", "unit": "1", "values": [0.2]}]})");
    auto d = loadLabData(p);
    REQUIRE_FALSE(d.has_value());
    CHECK(d.error().find(p.string()) != std::string::npos);
    CHECK(d.error().find("missing field 'quantity'") != std::string::npos);
  }
  SECTION("missing n with a mean") {
    auto p = writeFile("missing_n.json", R"({"observations": [{"rig": "drop_tower", "seed": "soybean", "quantity": "restitution", "unit": "1", "mean": 0.2}]})");
    auto d = loadLabData(p);
    REQUIRE_FALSE(d.has_value());
    CHECK(d.error().find("missing field 'n'") != std::string::npos);
  }
  SECTION("unknown rig") {
    auto p = writeFile("rig.json", R"({"observations": [{"rig": "drop_towr", "seed": "soybean", "quantity": "restitution", "unit": "1", "values": [0.2]}]})");
    auto d = loadLabData(p);
    REQUIRE_FALSE(d.has_value());
    CHECK(d.error().find(p.string()) != std::string::npos);
    CHECK(d.error().find("field 'rig': unknown rig 'drop_towr'") != std::string::npos);
    CHECK(d.error().find("piling_box") != std::string::npos);  // the allowed names are listed
  }
  SECTION("inconsistent units for one quantity") {
    auto p = writeFile("units.csv", "rig,seed,condition,quantity,unit,value\n"
                                    "ramp_45,soybean,,distance,mm,29\n"
                                    "ramp_45,red_bean,,distance,m,0.027\n");
    auto d = loadLabData(p);
    REQUIRE_FALSE(d.has_value());
    CHECK(d.error().find(p.string()) != std::string::npos);
    CHECK(d.error().find("field 'unit': inconsistent units for ramp_45/distance") != std::string::npos);
  }
  SECTION("a unit that does not fit the quantity") {
    auto p = writeFile("dim.json", R"({"observations": [{"rig": "ramp_45", "seed": "soybean", "quantity": "distance", "unit": "deg", "values": [29]}]})");
    auto d = loadLabData(p);
    REQUIRE_FALSE(d.has_value());
    CHECK(d.error().find("'deg' measures angle, but quantity 'distance' is a length") != std::string::npos);
  }
  SECTION("CSV header without a value column") {
    auto p = writeFile("header.csv", "rig,seed,quantity,unit\n");
    auto d = loadLabData(p);
    REQUIRE_FALSE(d.has_value());
    CHECK(d.error().find("line 1: missing field 'value'") != std::string::npos);
  }
  SECTION("a negative SD (it had been replaced by default_cv * |mean| without a word)") {
    auto p = writeFile("negsd.json", R"({"observations": [{"rig": "drop_tower", "seed": "soybean", "quantity": "restitution", "unit": "1", "mean": 0.2, "sd": -0.1, "n": 5}]})");
    auto d = loadLabData(p);
    REQUIRE_FALSE(d.has_value());
    CHECK(d.error().find(p.string()) != std::string::npos);
    CHECK(d.error().find("field 'sd' = -0.1 must be a finite number >= 0") != std::string::npos);
  }
  SECTION("a misspelt field is named with the allowed ones") {
    auto p = writeFile("typo.json", R"({"observations": [{"rig": "drop_tower", "seed": "soybean", "quantity": "restitution", "unit": "1", "mena": 0.2, "values": [0.2]}]})");
    auto d = loadLabData(p);
    REQUIRE_FALSE(d.has_value());
    CHECK(d.error().find("unknown field 'mena'") != std::string::npos);
    CHECK(d.error().find("sd_assumed") != std::string::npos);
  }
  SECTION("replicates and a summary together") {
    auto p = writeFile("both.json", R"({"observations": [{"rig": "drop_tower", "seed": "soybean", "quantity": "restitution", "unit": "1", "values": [0.2, 0.21], "sd": 0.3}]})");
    auto d = loadLabData(p);
    REQUIRE_FALSE(d.has_value());
    CHECK(d.error().find("field 'sd' is given beside 'values'") != std::string::npos);
  }
  SECTION("CSV cell that is not a number") {
    auto p = writeFile("nan.csv", "rig,seed,condition,quantity,unit,value\ndrop_tower,soybean,,restitution,1,abc\n");
    auto d = loadLabData(p);
    REQUIRE_FALSE(d.has_value());
    CHECK(d.error().find("line 2: field 'value': 'abc' is not a number") != std::string::npos);
  }
}

TEST_CASE("converter of lab_measurements.json gives the paper's values", "[gap]") {
  auto d = convertPaperLabData(std::filesystem::path(SEEDLAB_SOURCE_DIR) / "data/paper/lab_measurements.json", 0.10);
  REQUIRE(d.has_value());
  auto get = [&](const std::string& rig, const std::string& seed, const std::string& name) -> const Observation& {
    const int i = d->find({rig, seed, "", name, ""});
    REQUIRE(i >= 0);
    return d->obs[static_cast<std::size_t>(i)];
  };
  // Paper: drop tower e (Table 7), tilting box mu (Table 8), ramp S (Table 9), shear 42.6 kPa.
  CHECK(get("drop_tower", "soybean", "restitution").mean == Approx(0.193));
  CHECK(get("drop_tower", "red_bean", "restitution").mean == Approx(0.139));
  CHECK(get("drop_tower", "kidney_bean", "restitution").mean == Approx(0.259));
  CHECK(get("drop_tower", "soybean", "restitution").n == 5);
  CHECK(get("tilting_box", "soybean", "static_friction").mean == Approx(0.416));
  CHECK(get("tilting_box", "red_bean", "static_friction").mean == Approx(0.518));
  CHECK(get("tilting_box", "kidney_bean", "static_friction").mean == Approx(0.482));
  CHECK(get("ramp_45", "soybean", "distance").mean == Approx(29.0));
  CHECK(get("ramp_45", "kidney_bean", "distance").mean == Approx(13.1));
  CHECK(get("ramp_45", "kidney_bean", "distance").n == 7);
  CHECK(get("ramp_45", "kidney_bean", "distance").q.unit == "mm");
  CHECK(get("direct_shear", "soil", "peak_shear_stress").mean == Approx(42.6));
  CHECK(get("direct_shear", "soil", "peak_shear_stress").n == 3);
  // SDs are not in the paper: assumed as 10 % of the mean, and visibly so.
  const auto& o = get("drop_tower", "soybean", "restitution");
  CHECK(o.sdAssumed);
  CHECK(o.sd == Approx(0.0193));
  CHECK(d->obs.size() == 10);  // 3 seeds x 3 rigs + the shear box; the piling angle is withheld
  CHECK(labDataToJson(*d)["observations"][0]["sd_assumed"] == true);
}

TEST_CASE("default curve segments: peak of a shear curve, impact of a bounce, thirds of a heap slope", "[gap]") {
  Curve shear{"shear", "displacement", "mm", "shear_stress", "kPa", {0, 1, 2, 3, 4, 5, 6}, {0, 20, 38, 42, 40, 36, 35}, {}, {}};
  auto s = defaultSegments(shear);
  REQUIRE(s.size() == 3);
  CHECK(s[1].name == "peak");
  CHECK(s[1].xFrom < 3.0);
  CHECK(s[1].xTo > 3.0);  // the peak at 3 mm is inside the peak segment
  CHECK(s[0].name == "pre-peak");
  CHECK(s[2].name == "residual");
  Curve bounce{"bounce", "time", "s", "height", "mm", {0, 0.1, 0.2, 0.3, 0.4}, {200, 150, 0, 6, 2}, {}, {}};
  auto b = defaultSegments(bounce);
  REQUIRE(b.size() == 3);
  CHECK(b[1].name == "impact");
  CHECK(b[1].xFrom <= 0.2);
  CHECK(b[1].xTo >= 0.2);
}

#include "gap/paper_baselines.hpp"

TEST_CASE("naive and paper-calibrated baselines of the paper's data", "[gap]") {
  const auto file = std::filesystem::path(SEEDLAB_SOURCE_DIR) / "data/paper/lab_measurements.json";
  auto d = convertPaperLabData(file);
  REQUIRE(d.has_value());
  const auto naive = naiveBaseline(*d);
  const auto& soy = naive.baseParams["per_seed"]["soybean"];
  CHECK(soy["materials.seed_soil.restitution"].get<double>() == Approx(0.193));
  CHECK(soy["materials.seed_soil.static_friction"].get<double>() == Approx(0.416));
  // Energy balance on the ramp: mu_r = L sin45 / (L cos45 + S) = 70.71 / (70.71 + 29.0).
  CHECK(soy["materials.seed_soil.rolling_friction"].get<double>() == Approx(70.7107 / 99.7107).epsilon(1e-4));
  auto paper = paperCalibratedBaseline(file);
  REQUIRE(paper.has_value());
  CHECK(paper->baseParams["per_seed"]["red_bean"]["materials.seed_soil.restitution"] == 0.25);
  CHECK(paper->baseParams["per_seed"]["red_bean"]["materials.seed_soil.static_friction"] == 0.65);
  CHECK(paper->baseParams["per_seed"]["kidney_bean"]["materials.seed_soil.rolling_friction"] == 0.14);
}
