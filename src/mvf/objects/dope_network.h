// DOPE's network in libtorch (docs/references.md): VGG19 feature layers 0-22, DOPE's two reducing
// convolutions, then six stages, each with a belief branch `m{s}_2` (9 maps) and an affinity
// branch `m{s}_1` (16 maps); output stride 8; inference uses the last stage. Module and parameter
// names are those of DOPE's state_dict (`vgg.0.weight`, ..., `m6_1.12.bias`), so its weight files
// load by name.
// Reference: Tremblay et al., Deep Object Pose Estimation for Semantic Robotic Grasping of
// Household Objects, CoRL 2018.
#pragma once

#include <filesystem>
#include <utility>

#include <torch/torch.h>

namespace mvf {

class DopeNetworkImpl : public torch::nn::Module {
 public:
  // `width_divisor` divides every channel count (1 = DOPE; larger values make small test
  // networks of the same topology). `stages` in [1, 6].
  explicit DopeNetworkImpl(int width_divisor = 1, int stages = 6);

  // Input [N, 3, H, W] (normalised RGB; H and W multiples of 8); returns the last stage's belief
  // [N, 9, H/8, W/8] and affinity [N, 16, H/8, W/8] maps.
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& input);

 private:
  torch::nn::Sequential vgg_{nullptr};
  std::vector<torch::nn::Sequential> belief_, affinity_;  // per stage
};
TORCH_MODULE(DopeNetwork);

// Loads a DOPE weight file into `network` by parameter name: a `torch.save`d dict of tensors,
// with or without the `module.` prefix of a DataParallel model. libtorch cannot read the
// OrderedDict that `state_dict()` returns; convert such a file once with python3-torch:
//   python3 -c "import torch,sys; torch.save(dict(torch.load(sys.argv[1], map_location='cpu')), sys.argv[2])" IN OUT
// Throws std::runtime_error naming the file and the problem (unreadable, a missing or unexpected
// parameter, a shape mismatch).
void LoadDopeWeights(const std::filesystem::path& file, DopeNetwork& network);

}  // namespace mvf
