// Making a registry's backend from its options struct (util/registry.h), where the backend is
// registered: its default options, check and stamp through the struct's JSON binding and Check().
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <typeinfo>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "mvf/util/registry.h"

namespace mvf {

// Adds backend `name` to `registry`: made by `make` from its options (an Options struct with a
// JSON binding and Check(), util/options.h) and the registry's arguments; `stamp`, when given,
// stamps the files it reads besides the capture (scene/stage_cache.h's FileStamp).
template <class Options, class Interface, class... Args>
void AddBackend(BackendRegistry<Interface, Args...>* registry, std::string name, std::string summary,
                std::function<std::unique_ptr<Interface>(const Options& options, Args... args)> make,
                std::function<std::string(const Options& options)> stamp = {}) {
  BackendInfo info;
  info.name = std::move(name);
  info.summary = std::move(summary);
  info.default_options = [] { return nlohmann::json(Options()); };
  info.options_type = typeid(Options);
  info.check = [](const nlohmann::json& json, std::string* why) {
    Options options;
    try {
      options = json.get<Options>();
    } catch (const std::exception& error) {
      if (why) *why = error.what();
      return false;
    }
    return options.Check(why);
  };
  if (stamp) info.stamp = [stamp](const nlohmann::json& json) { return stamp(json.get<Options>()); };
  registry->Add(std::move(info), [make](const nlohmann::json& json, Args... args) {
    return make(json.get<Options>(), args...);
  });
}

// The chosen backend's options read as `Options`, when they are of that type: how a question
// that only some backends answer is asked of the options, without making the backend (the SIFT
// pass a pose refiner or a detector wants). nullopt for a backend with options of another type.
template <class Options>
std::optional<Options> ChosenOptionsIf(const BackendChoice& choice) {
  if (choice.registry().Info(choice.backend()).options_type != typeid(Options)) return std::nullopt;
  return choice.ChosenOptions().get<Options>();
}

// What a cache key hashes for `options` (structs with a JSON binding): their JSON, as one array,
// then the stamp of every backend chosen in them (BackendStampRecorder), so that a key covers the
// files each backend reads without anyone listing the backends.
template <class... Options>
std::vector<std::string> OptionsWithStamps(const Options&... options) {
  BackendStampRecorder recorder;
  std::vector<std::string> parts = {nlohmann::json::array({nlohmann::json(options)...}).dump()};
  parts.insert(parts.end(), recorder.stamps().begin(), recorder.stamps().end());
  return parts;
}

}  // namespace mvf
