// Parameter files: the default loads, and malformed files are rejected with
// every problem named by its JSON path (and the gland, where one is involved).
#include "endoswarm/controller/params.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

namespace endoswarm::controller {
namespace {

using nlohmann::json;

// The problems load_params reports for `document` (empty when it loads).
std::vector<Problem> problems_of(const json& document) {
  try {
    load_params(document);
  } catch (const ValidationError& e) {
    return e.problems();
  }
  return {};
}

// The message of the problem at `path`, or "" if there is none.
std::string message_at(const std::vector<Problem>& problems, const std::string& path) {
  for (const auto& p : problems)
    if (p.path == path) return p.message;
  return {};
}

json patched(const json& patch) {
  json d = default_params_json();
  d.merge_patch(patch);
  return d;
}

TEST(Params, DefaultFileLoadsAndUsesTheReducedFormEverywhere) {
  const auto& params = *default_params();
  EXPECT_EQ(params.version, 1);
  EXPECT_EQ(gland_names(params), (std::vector<std::string>{"obstacle", "crowding", "sociability",
                                                           "hunger", "energy", "delivery"}));
  for (const auto& taxis : params.taxes) {
    EXPECT_EQ(taxis.network.form, SensitivityForm::reduced);
    EXPECT_EQ(taxis.network.hidden_weights.size(),
              taxis.network.hidden * (taxis.network.inputs + 1));
  }
  EXPECT_EQ(params.taxis(Taxis::obstacle_avoid).network.inputs, 2u);
  EXPECT_EQ(params.glands[params.taxis(Taxis::seek_bin).network.gland].name, "delivery");
  EXPECT_EQ(params_document(params), default_params_json());
}

TEST(Params, ProvenanceListsTheTuningSeedsAndRejectsWhatIsNotASeed) {
  const auto& defaults = default_params()->provenance;
  ASSERT_EQ(defaults.tuned_on_study_seeds.size(), 32u);
  EXPECT_EQ(defaults.tuned_on_study_seeds.front(), 1u);
  EXPECT_EQ(defaults.tuned_on_study_seeds.back(), 32u);
  EXPECT_FALSE(defaults.note.empty());
  // Optional: a file without it loads with no tuning seeds.
  json without = default_params_json();
  without.erase("provenance");
  EXPECT_TRUE(load_params(without)->provenance.tuned_on_study_seeds.empty());
  const auto problems =
      problems_of(patched({{"provenance",
                            {{"tuned_on_study_seeds", {3, -1, 1.5, "7", 1073741825, 1073741824}},
                             {"note", std::string(4097, 'x')},
                             {"by", "me"}}}}));
  for (const char* path :
       {"/provenance/tuned_on_study_seeds/1", "/provenance/tuned_on_study_seeds/2",
        "/provenance/tuned_on_study_seeds/3", "/provenance/tuned_on_study_seeds/4",
        "/provenance/note", "/provenance/by"})
    EXPECT_FALSE(message_at(problems, path).empty()) << path;
  EXPECT_EQ(message_at(problems, "/provenance/tuned_on_study_seeds/0"), "");
  EXPECT_EQ(message_at(problems, "/provenance/tuned_on_study_seeds/5"), "");
  EXPECT_EQ(problems.size(), 6u);
  EXPECT_FALSE(message_at(problems_of(patched({{"provenance", {{"tuned_on_study_seeds", 5}}}})),
                          "/provenance/tuned_on_study_seeds")
                   .empty());
  EXPECT_FALSE(
      message_at(problems_of(patched({{"provenance", "seeds 1-32"}})), "/provenance").empty());
}

TEST(Params, NegativeAlphaIsRejectedNamingTheGland) {
  json d = default_params_json();
  d["glands"][2]["alpha"] = -0.5;
  const auto problems = problems_of(d);
  ASSERT_EQ(problems.size(), 1u);
  const std::string m = message_at(problems, "/glands/2/alpha");
  EXPECT_NE(m.find("sociability"), std::string::npos) << m;
  EXPECT_NE(m.find("must be at least 0 (got -0.5)"), std::string::npos) << m;
}

TEST(Params, StillFractionOutsideZeroOneIsRejected) {
  json d = default_params_json();
  d["wander"]["still_fraction"] = 1.5;
  const auto problems = problems_of(d);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_FALSE(message_at(problems, "/wander/still_fraction").empty());
  d["wander"]["still_fraction"] = 0.15;
  EXPECT_TRUE(problems_of(d).empty());
}

TEST(Params, BetaOutsideZeroOneIsRejectedNamingTheGland) {
  json d = default_params_json();
  d["glands"][0]["beta"] = 1.5;
  d["glands"][4]["beta"] = -0.1;
  const auto problems = problems_of(d);
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_NE(message_at(problems, "/glands/0/beta").find("obstacle"), std::string::npos);
  EXPECT_NE(message_at(problems, "/glands/0/beta").find("must be from 0 to 1 (got 1.5)"),
            std::string::npos);
  EXPECT_NE(message_at(problems, "/glands/4/beta").find("energy"), std::string::npos);
}

TEST(Params, WrongWeightShapesAreRejectedWithThePath) {
  json d = default_params_json();
  d["taxes"]["seek_bin"]["network"]["hidden_weights"].erase(0);
  d["taxes"]["cohesion"]["network"]["output_weights"][1].push_back(0.5);
  d["taxes"]["separation"]["network"]["hidden"] = 7;  // weights are for 6
  const auto problems = problems_of(d);
  EXPECT_NE(message_at(problems, "/taxes/seek_bin/network/hidden_weights").find("6 rows"),
            std::string::npos);
  EXPECT_NE(message_at(problems, "/taxes/cohesion/network/output_weights/1").find("7 numbers"),
            std::string::npos);
  EXPECT_FALSE(message_at(problems, "/taxes/separation/network/hidden_weights").empty());
  EXPECT_FALSE(message_at(problems, "/taxes/separation/network/output_weights/0").empty());
}

TEST(Params, WrongInputCountForATaxisIsRejected) {
  json d = default_params_json();
  d["taxes"]["obstacle_avoid"]["network"]["inputs"] = 3;
  const auto problems = problems_of(d);
  EXPECT_NE(message_at(problems, "/taxes/obstacle_avoid/network/inputs").find("takes 2 inputs"),
            std::string::npos);
}

TEST(Params, MissingFieldsAndWrongTypesAreAllListed) {
  json d = default_params_json();
  d["wander"].erase("forward_fraction");
  d["glands"][1]["alpha"] = "lots";
  d["faps"]["pickup"]["timeout_s"] = true;
  d.erase("approach");
  d["taxes"]["seek_power"]["network"]["hidden_weights"][0][1] = "x";
  const auto problems = problems_of(d);
  EXPECT_EQ(problems.size(), 5u);
  EXPECT_EQ(message_at(problems, "/wander/forward_fraction"), "is required");
  EXPECT_NE(message_at(problems, "/glands/1/alpha").find("must be a number (got a string)"),
            std::string::npos);
  EXPECT_EQ(message_at(problems, "/faps/pickup/timeout_s"), "must be a number (got true)");
  EXPECT_EQ(message_at(problems, "/approach"), "is required");
  EXPECT_FALSE(message_at(problems, "/taxes/seek_power/network/hidden_weights/0/1").empty());
}

TEST(Params, WhatListsEveryProblem) {
  json d = default_params_json();
  d["glands"][0]["alpha"] = -1;
  d["glands"][3]["beta"] = 2;
  try {
    load_params(d);
    FAIL() << "accepted";
  } catch (const ValidationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("2 problems"), std::string::npos) << what;
    EXPECT_NE(what.find("/glands/0/alpha"), std::string::npos) << what;
    EXPECT_NE(what.find("/glands/3/beta"), std::string::npos) << what;
  }
}

TEST(Params, UnknownVersionIsRejected) {
  EXPECT_NE(message_at(problems_of(patched({{"version", 2}})), "/version").find("unsupported"),
            std::string::npos);
  json d = default_params_json();
  d.erase("version");
  EXPECT_FALSE(message_at(problems_of(d), "/version").empty());
}

TEST(Params, UnknownKeysGlandsAndFunctionsAreRejected) {
  json d = default_params_json();
  d["wander"]["forwrd_fraction"] = 0.1;
  d["taxes"]["seek_rubbish"]["sensitivity"]["gland"] = "appetite";
  d["glands"][5]["activation"]["function"] = "telepathy";
  d["glands"][5]["stimulation"] = "eq2";
  const auto problems = problems_of(d);
  EXPECT_EQ(problems.size(), 4u);
  EXPECT_NE(message_at(problems, "/wander/forwrd_fraction").find("not a known field"),
            std::string::npos);
  EXPECT_NE(message_at(problems, "/taxes/seek_rubbish/sensitivity/gland").find("appetite"),
            std::string::npos);
  EXPECT_NE(message_at(problems, "/glands/5/activation/function").find("delivery"),
            std::string::npos);
  EXPECT_NE(message_at(problems, "/glands/5/stimulation").find("eq1"), std::string::npos);
}

TEST(Params, DuplicateAndBadGlandNamesAreRejected) {
  json d = default_params_json();
  d["glands"][1]["name"] = "obstacle";
  d["glands"][2]["name"] = "Bad Name";
  const auto problems = problems_of(d);
  EXPECT_NE(message_at(problems, "/glands/1/name").find("twice"), std::string::npos);
  EXPECT_NE(message_at(problems, "/glands/2/name").find("snake_case"), std::string::npos);
}

TEST(Params, TooManyGlandsAndNonObjectDocumentsAreRejected) {
  json d = default_params_json();
  for (int i = 0; i < 3; ++i) {
    json g = d["glands"][0];
    g["name"] = "extra" + std::to_string(i);
    d["glands"].push_back(g);
  }
  EXPECT_NE(message_at(problems_of(d), "/glands").find("1 to 8"), std::string::npos);
  EXPECT_FALSE(message_at(problems_of(json::array()), "").empty());
}

TEST(Params, GeneralSensitivityIsReadWithItsShapeChecked) {
  json d = default_params_json();
  const std::size_t glands = d["glands"].size();
  json input = json::array(), hidden = json::array();
  for (int i = 0; i < 3; ++i) input.push_back(std::vector<double>(glands, 0.5));
  for (int j = 0; j < 7; ++j) hidden.push_back(std::vector<double>(glands, -1.0));
  d["taxes"]["obstacle_avoid"]["sensitivity"] = {{"input", input}, {"hidden", hidden}};
  const auto params = load_params(d);
  const auto& net = params->taxis(Taxis::obstacle_avoid).network;
  EXPECT_EQ(net.form, SensitivityForm::general);
  EXPECT_EQ(net.input_sensitivity.size(), 3 * glands);
  EXPECT_EQ(net.hidden_sensitivity[0], -1.0);
  d["taxes"]["obstacle_avoid"]["sensitivity"]["input"].erase(0);
  EXPECT_NE(message_at(problems_of(d), "/taxes/obstacle_avoid/sensitivity/input").find("3 rows"),
            std::string::npos);
}

TEST(Params, OverridesAreAMergePatchAndValidated) {
  const auto params = params_with_overrides({{"faps", {{"pickup", {{"timeout_s", 3.0}}}}}});
  EXPECT_EQ(params->pickup.timeout_s, 3.0);
  EXPECT_EQ(params->drop.timeout_s, default_params()->drop.timeout_s);
  EXPECT_THROW(params_with_overrides({{"faps", {{"drop", {{"success_probability", 1.5}}}}}}),
               ValidationError);
}

}  // namespace
}  // namespace endoswarm::controller
