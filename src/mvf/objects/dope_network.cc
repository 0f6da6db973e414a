#include "mvf/objects/dope_network.h"

#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mvf/util/check.h"

namespace mvf {

namespace {

torch::nn::Conv2d Conv(int in, int out, int kernel) {
  return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, kernel).padding(kernel / 2));
}

torch::nn::ReLU Relu() { return torch::nn::ReLU(torch::nn::ReLUOptions().inplace(true)); }

// VGG19 feature layers 0-22 and DOPE's layers 23-26; indices (the parameter names) as in
// torchvision, max pooling included.
torch::nn::Sequential VggFeatures(int d) {
  torch::nn::Sequential layers;
  int channels = 3;
  for (const int v : {64, 64, 0, 128, 128, 0, 256, 256, 256, 256, 0, 512, 512}) {
    if (v == 0) {
      layers->push_back(torch::nn::MaxPool2d(torch::nn::MaxPool2dOptions(2).stride(2)));
      continue;
    }
    layers->push_back(Conv(channels, v / d, 3));
    layers->push_back(Relu());
    channels = v / d;
  }
  layers->push_back(Conv(channels, 256 / d, 3));
  layers->push_back(Relu());
  layers->push_back(Conv(256 / d, 128 / d, 3));
  layers->push_back(Relu());
  return layers;
}

torch::nn::Sequential Stage(int in, int out, bool first, int d) {
  const int hidden = 128 / d;
  torch::nn::Sequential layers;
  if (first) {
    layers->push_back(Conv(in, hidden, 3));
    layers->push_back(Relu());
    layers->push_back(Conv(hidden, hidden, 3));
    layers->push_back(Relu());
    layers->push_back(Conv(hidden, hidden, 3));
    layers->push_back(Relu());
    layers->push_back(Conv(hidden, 512 / d, 1));
    layers->push_back(Relu());
    layers->push_back(Conv(512 / d, out, 1));
    return layers;
  }
  layers->push_back(Conv(in, hidden, 7));
  layers->push_back(Relu());
  for (int i = 0; i < 4; ++i) {
    layers->push_back(Conv(hidden, hidden, 7));
    layers->push_back(Relu());
  }
  layers->push_back(Conv(hidden, hidden, 1));
  layers->push_back(Relu());
  layers->push_back(Conv(hidden, out, 1));
  return layers;
}

}  // namespace

DopeNetworkImpl::DopeNetworkImpl(int width_divisor, int stages) {
  THROW_CHECK(width_divisor >= 1 && 128 % width_divisor == 0);
  THROW_CHECK(stages >= 1 && stages <= 6);
  const int d = width_divisor;
  vgg_ = register_module("vgg", VggFeatures(d));
  const int features = 128 / d;
  for (int s = 1; s <= stages; ++s) {
    const int in = s == 1 ? features : features + 9 + 16;
    // Registered in the order of DOPE's state_dict: m{s}_1 (affinity) after m{s}_2 (belief).
    belief_.push_back(register_module("m" + std::to_string(s) + "_2", Stage(in, 9, s == 1, d)));
    affinity_.push_back(register_module("m" + std::to_string(s) + "_1", Stage(in, 16, s == 1, d)));
  }
}

std::pair<torch::Tensor, torch::Tensor> DopeNetworkImpl::forward(const torch::Tensor& input) {
  const torch::Tensor features = vgg_->forward(input);
  torch::Tensor belief = belief_[0]->forward(features);
  torch::Tensor affinity = affinity_[0]->forward(features);
  for (std::size_t s = 1; s < belief_.size(); ++s) {
    const torch::Tensor joined = torch::cat({belief, affinity, features}, 1);
    belief = belief_[s]->forward(joined);
    affinity = affinity_[s]->forward(joined);
  }
  return {belief, affinity};
}

void LoadDopeWeights(const std::filesystem::path& file, DopeNetwork& network) {
  const auto fail = [&](const std::string& problem) { throw std::runtime_error(file.string() + ": " + problem); };
  std::ifstream in(file, std::ios::binary);
  if (!in) fail("cannot open the DOPE weight file");
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  c10::IValue value;
  try {
    value = torch::pickle_load(bytes);
  } catch (const std::exception& e) {
    fail(std::string("not a torch.save'd dict of tensors (an OrderedDict state_dict must be converted, see "
                     "docs/formats.md): ") + e.what());
  }
  if (!value.isGenericDict()) fail("expected a dict of tensors");
  std::map<std::string, torch::Tensor> tensors;
  for (const auto& item : value.toGenericDict()) {
    if (!item.key().isString() || !item.value().isTensor()) fail("expected a dict from names to tensors");
    std::string name = item.key().toStringRef();
    if (name.rfind("module.", 0) == 0) name = name.substr(7);
    tensors[name] = item.value().toTensor();
  }
  torch::NoGradGuard no_grad;
  std::size_t used = 0;
  for (auto& parameter : network->named_parameters()) {
    const auto it = tensors.find(parameter.key());
    if (it == tensors.end()) fail("missing parameter '" + parameter.key() + "'");
    if (it->second.sizes() != parameter.value().sizes()) {
      std::ostringstream problem;
      problem << "parameter '" << parameter.key() << "' has shape " << it->second.sizes() << ", the network expects "
              << parameter.value().sizes();
      fail(problem.str());
    }
    parameter.value().copy_(it->second.to(parameter.value().dtype()));
    ++used;
  }
  if (used != tensors.size()) {
    for (const auto& [name, tensor] : tensors) {
      if (!network->named_parameters().contains(name)) fail("unexpected parameter '" + name + "'");
    }
  }
}

}  // namespace mvf
