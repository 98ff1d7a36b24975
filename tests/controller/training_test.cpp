// Backpropagation lowers each network's loss below a stated bound, and the
// default weights are exactly what training produces.
#include "endoswarm/controller/training.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace endoswarm::controller {
namespace {

TrainingParams small_budget() {
  TrainingParams t;
  t.seed = 5;
  t.epochs = 300;
  t.samples = 128;
  t.learning_rate = 0.02;
  return t;
}

TEST(Training, LowersTheLossBelowTheBound) {
  for (std::size_t i = 0; i < taxis_count; ++i) {
    const auto taxis = static_cast<Taxis>(i);
    NetworkParams net;
    net.inputs = taxis_input_count(taxis);
    net.hidden = 6;
    const TrainingResult r = train_network(taxis, net, small_budget());
    EXPECT_LT(r.final_loss, 0.02) << taxis_name(taxis);
    EXPECT_LT(r.final_loss, 0.2 * r.initial_loss) << taxis_name(taxis);
    // And on samples it never saw.
    EXPECT_LT(network_loss(taxis, net, 256, 99), 0.03) << taxis_name(taxis);
  }
}

TEST(Training, DefaultWeightsHaveALowLossOnFreshSamples) {
  const auto& params = *default_params();
  for (std::size_t i = 0; i < taxis_count; ++i) {
    const auto taxis = static_cast<Taxis>(i);
    EXPECT_LT(network_loss(taxis, params.taxes[i].network, 512, 1234), 0.01) << taxis_name(taxis);
  }
}

TEST(Training, IsDeterministic) {
  NetworkParams a, b;
  a.inputs = b.inputs = 3;
  a.hidden = b.hidden = 4;
  train_network(Taxis::seek_power, a, small_budget());
  train_network(Taxis::seek_power, b, small_budget());
  EXPECT_EQ(a.hidden_weights, b.hidden_weights);
  EXPECT_EQ(a.output_weights, b.output_weights);
}

// One network trained with the file's own settings reproduces its weights bit
// for bit (the CLI test regenerates the whole file).
TEST(Training, ReproducesTheDefaultSeekRubbishWeightsExactly) {
  const auto& params = *default_params();
  const NetworkParams& stored = params.taxis(Taxis::seek_rubbish).network;
  NetworkParams net;
  net.inputs = stored.inputs;
  net.hidden = stored.hidden;
  train_network(Taxis::seek_rubbish, net, params.training);
  EXPECT_EQ(network_json(net), params_document(params)["taxes"]["seek_rubbish"]["network"]);
}

TEST(Training, HandSetPartMatchesTheDefaultFile) {
  nlohmann::json stored = default_params_json();
  nlohmann::json hand = hand_set_document();
  for (auto& [name, taxis] : stored["taxes"].items()) {
    taxis["network"].erase("hidden_weights");
    taxis["network"].erase("output_weights");
  }
  EXPECT_EQ(hand, stored);
}

TEST(Training, FileTextIsTwoSpaceJsonWithATrailingNewline) {
  const std::string text = params_file_text({{"a", 1.5}, {"b", {1, 2}}});
  EXPECT_EQ(text, "{\n  \"a\": 1.5,\n  \"b\": [\n    1,\n    2\n  ]\n}\n");
  std::ifstream file(std::string(ENDOSWARM_SOURCE_DIR) + "/controller/params/default.json",
                     std::ios::binary);
  std::stringstream contents;
  contents << file.rdbuf();
  EXPECT_EQ(contents.str(), params_file_text(default_params_json()));
}

}  // namespace
}  // namespace endoswarm::controller
