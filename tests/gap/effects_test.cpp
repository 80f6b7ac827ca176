// The effect catalogue: validation and config composition (on the synthetic stand-in's catalogue,
// tests/gap/synthetic_effects.json; the shipped one is checked in rig_effects_test.cpp).
#include <catch2/catch.hpp>

#include <set>

#include "gap/effects.hpp"
#include "gap/lab_data.hpp"
#include "synthetic_simulator.hpp"

using namespace dem::gap;

TEST_CASE("synthetic catalogue: the nine effects of gap.md, with priors, rigs and config keys", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  std::set<std::string> names;
  for (const auto& e : cat.effects) names.insert(e.name);
  for (const char* n : {"multi_contact_correction", "shape_fidelity", "size_shape_spread", "bed_plasticity",
                        "bed_roughness", "rolling_model", "moist_adhesion", "air_drag", "instrument"})
    CHECK(names.contains(n));
  for (const auto& e : cat.effects) {
    INFO(e.name);
    CHECK_FALSE(e.description.empty());
    CHECK_FALSE(e.rigs.empty());
    for (const auto& p : e.params) CHECK(p.lo < p.hi);
    for (const auto& [k, v] : e.configKeys.items()) {
      const bool prefixed = k.rfind("engine.", 0) == 0 || k.rfind("particles.", 0) == 0 ||
                            k.rfind("instrument.", 0) == 0 || k.rfind("rig.", 0) == 0 || k.rfind("run.", 0) == 0;
      CHECK(prefixed);
    }
  }
  // gap.md's table: which rigs each effect touches.
  CHECK(cat.find("air_drag")->rigs == std::vector<std::string>{"drop_tower"});
  CHECK(cat.find("bed_roughness")->touches("tilting_box"));
  CHECK(cat.find("bed_roughness")->touches("ramp_45"));
  CHECK_FALSE(cat.find("bed_roughness")->touches("drop_tower"));
  CHECK(cat.find("instrument")->touches("piling_box"));
}

TEST_CASE("composeConfig substitutes parameters into the effect's config keys", "[gap]") {
  const auto cat = test::syntheticCatalogue();
  Model m = test::syntheticBaseline();
  m.effects.push_back({"air_drag", {0.8}});
  m.effects.push_back({"bed_roughness", {1.5}});
  auto cfg = composeConfig(m, cat);
  REQUIRE(cfg.has_value());
  CHECK((*cfg)["engine.air_drag"] == true);
  CHECK((*cfg)["engine.air_drag_cd"] == 0.8);
  CHECK((*cfg)["engine.air_density_kg_m3"] == 1.204);
  CHECK((*cfg)["run.bed"] == "frozen");
  CHECK((*cfg)["rig.bed_particle_radius_mm"] == 1.5);
  CHECK((*cfg)["materials.seed_soil.restitution"] == 0.25);
  CHECK(m.label() == "air_drag+bed_roughness");
  SECTION("for one rig, only the effects that declare it contribute; the baseline reaches every rig") {
    auto drop = composeConfig(m, cat, "drop_tower");   // air drag declares the drop tower only
    REQUIRE(drop.has_value());
    CHECK((*drop)["engine.air_drag_cd"] == 0.8);
    CHECK_FALSE(drop->contains("run.bed"));             // bed roughness: tilting box and ramp
    auto tilt = composeConfig(m, cat, "tilting_box");
    REQUIRE(tilt.has_value());
    CHECK_FALSE(tilt->contains("engine.air_drag_cd"));
    CHECK((*tilt)["run.bed"] == "frozen");
    CHECK((*tilt)["materials.seed_soil.restitution"] == 0.25);
    // A model outside the prior is refused for any rig, declared or not.
    Model bad = test::syntheticBaseline();
    bad.effects.push_back({"air_drag", {3.0}});
    CHECK_FALSE(composeConfig(bad, cat, "tilting_box").has_value());
  }
  SECTION("a value outside the prior is refused, naming the parameter and the range") {
    Model bad = test::syntheticBaseline();
    bad.effects.push_back({"air_drag", {3.0}});
    auto r = composeConfig(bad, cat);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().find("drag_coefficient") != std::string::npos);
    CHECK(r.error().find("[0.3, 1.5]") != std::string::npos);
  }
  SECTION("unknown effect and wrong arity") {
    Model bad;
    bad.effects.push_back({"magic", {1.0}});
    CHECK(composeConfig(bad, cat).error().find("unknown effect 'magic'") != std::string::npos);
    Model bad2;
    bad2.effects.push_back({"rolling_model", {0.5}});
    CHECK(composeConfig(bad2, cat).error().find("has 2 parameters, got 1") != std::string::npos);
  }
}

TEST_CASE("catalogue validation: bad entries are refused with the field named", "[gap]") {
  auto base = nlohmann::json::parse(R"({"effects": [{"name": "x", "rigs": ["drop_tower"],
      "config": {"engine.x": "$a"}, "params": [{"key": "a", "lo": 0.1, "hi": 1.0}]}]})");
  REQUIRE(effectCatalogueFromJson(base, "cat.json").has_value());
  auto j = base;
  j["effects"][0]["rigs"] = {"wind_tunnel"};
  CHECK(effectCatalogueFromJson(j, "cat.json").error().find("unknown rig 'wind_tunnel'") != std::string::npos);
  j = base;
  j["effects"][0]["config"] = {{"engine.x", "$b"}};
  CHECK(effectCatalogueFromJson(j, "cat.json").error().find("'$b', which is not a declared parameter") != std::string::npos);
  j = base;
  j["effects"][0]["config"] = {{"output.restitution_scale", "$a"}};  // a correction of a rig's output
  CHECK(effectCatalogueFromJson(j, "cat.json").error().find("must start with engine.") != std::string::npos);
  j = base;
  j["effects"][0]["params"][0]["hi"] = 0.05;
  CHECK(effectCatalogueFromJson(j, "cat.json").error().find("need lo < hi") != std::string::npos);
  j = base;
  j["effects"][0]["params"][0]["scale"] = "log";
  j["effects"][0]["params"][0]["lo"] = 0.0;
  CHECK(effectCatalogueFromJson(j, "cat.json").error().find("lo > 0") != std::string::npos);
}

TEST_CASE("log-scale priors map the unit interval log-uniformly", "[gap]") {
  EffectParam p{"g", 0.01, 1.0, "J/m2", ParamScale::Log, ""};
  CHECK(p.fromUnit(0.5) == Approx(0.1));
  CHECK(p.toUnit(0.1) == Approx(0.5));
  EffectParam q{"b", 0.2, 1.0, "1", ParamScale::Linear, ""};
  CHECK(q.fromUnit(0.25) == Approx(0.4));
}
