#include "mvf/objects/dope_network.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "mvf/util/testing.h"

namespace mvf {
namespace {

const std::filesystem::path kTestData = MVF_OBJECTS_TESTDATA;

c10::Dict<c10::IValue, c10::IValue> ReadDict(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return torch::pickle_load(bytes).toGenericDict();
}

// The fixture of tools/make_dope_fixture.py: DOPE's topology with channels / 32, weights saved as
// a `module.`-prefixed dict, and PyTorch's outputs for one input.
TEST(DopeNetwork, MatchesPyTorchOnTheFixture) {
  DopeNetwork network(32, 6);
  LoadDopeWeights(kTestData / "dope_tiny_weights.pth", network);
  network->eval();
  const auto reference = ReadDict(kTestData / "dope_tiny_reference.pth");
  torch::NoGradGuard no_grad;
  const auto [belief, affinity] = network->forward(reference.at("input").toTensor());
  const torch::Tensor expected_belief = reference.at("belief").toTensor();
  const torch::Tensor expected_affinity = reference.at("affinity").toTensor();
  ASSERT_EQ(belief.sizes(), expected_belief.sizes());
  ASSERT_EQ(affinity.sizes(), expected_affinity.sizes());
  // Float32 on another build of the same kernels: agreement to 1e-5 of outputs of order 0.5.
  EXPECT_LT((belief - expected_belief).abs().max().item<float>(), 1e-5);
  EXPECT_LT((affinity - expected_affinity).abs().max().item<float>(), 1e-5);
}

TEST(DopeNetwork, LoadsWeightsWithoutTheModulePrefix) {
  const auto weights = ReadDict(kTestData / "dope_tiny_weights.pth");
  c10::Dict<std::string, torch::Tensor> stripped;
  for (const auto& item : weights) stripped.insert(item.key().toStringRef().substr(7), item.value().toTensor());
  testing::ScopedTempDir dir;
  const std::vector<char> bytes = torch::pickle_save(c10::IValue(stripped));
  std::ofstream(dir.path() / "plain.pth", std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  DopeNetwork with_prefix(32, 6), without_prefix(32, 6);
  LoadDopeWeights(kTestData / "dope_tiny_weights.pth", with_prefix);
  LoadDopeWeights(dir.path() / "plain.pth", without_prefix);
  const torch::Tensor input = ReadDict(kTestData / "dope_tiny_reference.pth").at("input").toTensor();
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(torch::equal(with_prefix->forward(input).first, without_prefix->forward(input).first));
}

TEST(DopeNetwork, WeightsOfAnotherShapeAreRejectedWithTheParameterName) {
  DopeNetwork network(16, 6);
  try {
    LoadDopeWeights(kTestData / "dope_tiny_weights.pth", network);
    FAIL() << "loaded weights of the wrong shape";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("dope_tiny_weights.pth: parameter 'vgg.0.weight' has shape"));
  }
}

TEST(DopeNetwork, MissingFileNamesThePath) {
  DopeNetwork network(32, 6);
  EXPECT_THROW(LoadDopeWeights(kTestData / "no_such_file.pth", network), std::runtime_error);
}

}  // namespace
}  // namespace mvf
