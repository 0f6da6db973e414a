#include "mvf/util/registry.h"

#include <nlohmann/json.hpp>

#include "mvf/util/options_json.h"

namespace mvf {

std::vector<std::string> BackendRegistryBase::Names() const {
  std::vector<std::string> names;
  for (const BackendInfo& info : infos_) names.push_back(info.name);
  return names;
}

std::string BackendRegistryBase::Choices() const {
  std::string text;
  for (const BackendInfo& info : infos_) text += (text.empty() ? "" : ", ") + info.name;
  return text;
}

bool BackendRegistryBase::Has(std::string_view name) const {
  for (const BackendInfo& info : infos_) {
    if (info.name == name) return true;
  }
  return false;
}

std::size_t BackendRegistryBase::IndexOf(const std::string& name) const {
  for (std::size_t i = 0; i < infos_.size(); ++i) {
    if (infos_[i].name == name) return i;
  }
  throw std::runtime_error("unknown " + seam_ + " '" + name + "' (one of: " + Choices() + ")");
}

const BackendInfo& BackendRegistryBase::Info(const std::string& name) const { return infos_[IndexOf(name)]; }

nlohmann::json BackendRegistryBase::DefaultOptions(const std::string& name) const {
  return Info(name).default_options();
}

bool BackendRegistryBase::CheckOptions(const std::string& name, const nlohmann::json& options, std::string* why) const {
  return Info(name).check(options, why);
}

std::string BackendRegistryBase::Stamp(const std::string& name, const nlohmann::json& options) const {
  const BackendInfo& info = Info(name);
  return info.stamp ? info.stamp(options) : std::string();
}

void BackendRegistryBase::AddInfo(BackendInfo info) {
  if (info.name.empty() || Has(info.name)) {
    throw std::logic_error(seam_ + " registry: empty or repeated name '" + info.name + "'");
  }
  infos_.push_back(std::move(info));
}

BackendChoice::BackendChoice(const BackendRegistryBase& registry, std::string backend)
    : registry_(&registry), backend_(std::move(backend)), given_(std::make_unique<nlohmann::json>(nlohmann::json::object())) {}

BackendChoice::BackendChoice(const BackendChoice& other)
    : registry_(other.registry_), backend_(other.backend_), given_(std::make_unique<nlohmann::json>(*other.given_)) {}

BackendChoice& BackendChoice::operator=(const BackendChoice& other) {
  registry_ = other.registry_;
  backend_ = other.backend_;
  *given_ = *other.given_;
  return *this;
}

BackendChoice::~BackendChoice() = default;

nlohmann::json BackendChoice::Options(const std::string& name) const {
  nlohmann::json options = registry_->DefaultOptions(name);
  if (const auto it = given_->find(name); it != given_->end()) options.merge_patch(*it);
  return options;
}

nlohmann::json BackendChoice::ChosenOptions() const { return Options(backend_); }

void BackendChoice::SetOptions(const std::string& name, const nlohmann::json& options) {
  if (const std::optional<std::string> key = UnknownOptionKey(options, registry_->DefaultOptions(name))) {
    throw std::runtime_error(registry_->seam() + " '" + name + "': unknown option '" + *key + "'");
  }
  (*given_)[name] = options;
}

bool BackendChoice::Check(std::string* why) const {
  if (!registry_->Has(backend_)) {
    if (why) *why = "backend = \"" + backend_ + "\": not a " + registry_->seam() + " (one of: " + registry_->Choices() + ")";
    return false;
  }
  std::string sub;
  if (!registry_->CheckOptions(backend_, ChosenOptions(), &sub)) {
    if (why) *why = backend_ + "." + sub;
    return false;
  }
  return true;
}

std::string BackendChoice::Stamp() const { return registry_->Stamp(backend_, ChosenOptions()); }

namespace {
thread_local BackendStampRecorder* active_stamp_recorder = nullptr;
}  // namespace

BackendStampRecorder::BackendStampRecorder() : outer_(active_stamp_recorder) { active_stamp_recorder = this; }

BackendStampRecorder::~BackendStampRecorder() { active_stamp_recorder = outer_; }

void to_json(nlohmann::json& json, const BackendChoice& choice) {
  json = {{"backend", choice.backend()}};
  for (const std::string& name : choice.registry().Names()) json[name] = choice.Options(name);
  if (active_stamp_recorder != nullptr) active_stamp_recorder->stamps_.push_back(choice.Stamp());
}

void from_json(const nlohmann::json& json, BackendChoice& choice) {
  if (!json.is_object()) throw std::runtime_error("a backend choice must be an object {\"backend\": NAME, NAME: {...}}");
  for (const auto& [key, value] : json.items()) {
    if (key == "backend") {
      choice.SetBackend(value.get<std::string>());
    } else {
      // SetOptions rejects a key the backend's options lack (a --config file's keys were checked
      // before, each named with its whole path: io/json_fields.h).
      choice.SetOptions(key, value);
    }
  }
}

}  // namespace mvf
