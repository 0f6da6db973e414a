// Registered backends (docs/architecture.md, "Adding a backend"). A seam with interchangeable
// methods (the pose refiner, the depth estimator, the primitive segmenter, the keypoint detector)
// has one interface and one BackendRegistry; each method is registered with a BackendInfo (its
// name, its options through its options struct's JSON binding, util/options.h, and the files it
// reads besides the capture: its cache stamp) and a function that makes it. An options struct holds the choice as a
// BackendChoice, whose JSON is {"backend": NAME, NAME: {options}, ...} with every registered
// backend's options under its name; the CLI offers the registered names (cli/common.h).
#pragma once

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeindex>
#include <typeinfo>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace mvf {

// What a registry knows of each backend, whatever the interface: its name, its options (as JSON,
// through its options struct's binding) and the files it reads besides the capture.
struct BackendInfo {
  std::string name;
  std::string summary;  // one line, for --help
  std::function<nlohmann::json()> default_options;
  // Whether `options` read as its options and pass their Check(); `why` names the key relative
  // to its options.
  std::function<bool(const nlohmann::json& options, std::string* why)> check;
  // A stamp of the files it reads besides the capture, for cache keys; empty: it reads none.
  std::function<std::string(const nlohmann::json& options)> stamp;
  // The type of its options struct (registry_json.h's ChosenOptionsIf reads them as it).
  std::type_index options_type = typeid(void);
};

// The part of a registry that does not depend on the interface (a BackendChoice's view of it).
class BackendRegistryBase {
 public:
  explicit BackendRegistryBase(std::string seam) : seam_(std::move(seam)) {}
  // What the backends are, for messages: "keypoint detector".
  const std::string& seam() const { return seam_; }
  // The registered names, in registration order; "a, b, c".
  std::vector<std::string> Names() const;
  std::string Choices() const;
  bool Has(std::string_view name) const;
  // Backend `name`; std::runtime_error "unknown SEAM 'name' (one of: a, b)" for another name.
  const BackendInfo& Info(const std::string& name) const;
  nlohmann::json DefaultOptions(const std::string& name) const;
  bool CheckOptions(const std::string& name, const nlohmann::json& options, std::string* why) const;
  std::string Stamp(const std::string& name, const nlohmann::json& options) const;

 protected:
  // Throws std::logic_error for an empty or repeated name.
  void AddInfo(BackendInfo info);
  std::size_t IndexOf(const std::string& name) const;

 private:
  std::string seam_;
  std::vector<BackendInfo> infos_;  // registration order
};

template <class Interface, class... Args>
class TypedBackendChoice;

// The backends of a seam whose backends are made, from their options and `Args`, as `Interface`.
// Built-in backends are added where the registry is defined (one line each); a program or test
// may add its own before it runs.
template <class Interface, class... Args>
class BackendRegistry final : public BackendRegistryBase {
 public:
  using MakeFunction = std::function<std::unique_ptr<Interface>(const nlohmann::json& options, Args... args)>;
  using Choice = TypedBackendChoice<Interface, Args...>;
  using BackendRegistryBase::BackendRegistryBase;

  // registry_json.h's AddBackend makes both from an options struct.
  void Add(BackendInfo info, MakeFunction make) {
    AddInfo(std::move(info));
    makers_.push_back(std::move(make));
  }
  // Makes backend `name` from its options (which must pass CheckOptions).
  std::unique_ptr<Interface> Make(const std::string& name, const nlohmann::json& options, Args... args) const {
    return makers_[IndexOf(name)](options, args...);
  }

 private:
  std::vector<MakeFunction> makers_;
};

// The choice of one backend of a registry and the options of each of its backends: those given
// (from JSON or SetOptions), else the backend's defaults. Copies share the registry. An options
// struct holds one as its registry's `Choice` (TypedBackendChoice), which makes the backend.
class BackendChoice {
 public:
  BackendChoice(const BackendRegistryBase& registry, std::string backend);
  BackendChoice(const BackendChoice& other);
  BackendChoice& operator=(const BackendChoice& other);
  ~BackendChoice();

  const BackendRegistryBase& registry() const { return *registry_; }
  // The chosen backend's name (checked by Check(), not here).
  const std::string& backend() const { return backend_; }
  void SetBackend(std::string name) { backend_ = std::move(name); }
  // Backend `name`'s options, as JSON; and the chosen one's.
  nlohmann::json Options(const std::string& name) const;
  nlohmann::json ChosenOptions() const;
  // Sets backend `name`'s options (all of them: absent keys take its defaults when read).
  // std::runtime_error "SEAM 'name': unknown option 'a.b'" for a key its options lack, and for an
  // unknown name.
  void SetOptions(const std::string& name, const nlohmann::json& options);
  // The chosen backend is registered and its options pass its check (the others are not used);
  // `why` names the key relative to this choice: "dope.max_height = 10: must be in [64, 4096]".
  bool Check(std::string* why) const;
  // The chosen backend's stamp (BackendRegistryBase::Stamp).
  std::string Stamp() const;

 private:
  const BackendRegistryBase* registry_;
  std::string backend_;
  std::unique_ptr<nlohmann::json> given_;  // an object: backend name -> its options as given
};

// A BackendChoice that knows its registry's interface: Make() builds the chosen backend with its
// options. Declared as REGISTRY::Choice, e.g. `PoseRefinerRegistry::Choice pose_refiner{...}`.
template <class Interface, class... Args>
class TypedBackendChoice final : public BackendChoice {
 public:
  TypedBackendChoice(const BackendRegistry<Interface, Args...>& registry, std::string backend)
      : BackendChoice(registry, std::move(backend)), typed_registry_(&registry) {}
  // The chosen backend, made from its options (which must pass Check()).
  std::unique_ptr<Interface> Make(Args... args) const {
    return typed_registry_->Make(backend(), ChosenOptions(), args...);
  }

 private:
  const BackendRegistry<Interface, Args...>* typed_registry_;
};

// {"backend": NAME, NAME: {options}, ...} with every registered backend; reading takes "backend"
// and the options of the backends it names (other keys throw std::runtime_error).
void to_json(nlohmann::json& json, const BackendChoice& choice);
void from_json(const nlohmann::json& json, BackendChoice& choice);

// While one is alive, every BackendChoice that its thread writes as JSON adds its stamp here
// (the innermost recorder's), so that a cache key made from the JSON of some options and these
// stamps covers every backend chosen in them, however deep: registry_json.h's OptionsWithStamps.
class BackendStampRecorder {
 public:
  BackendStampRecorder();
  ~BackendStampRecorder();
  BackendStampRecorder(const BackendStampRecorder&) = delete;
  BackendStampRecorder& operator=(const BackendStampRecorder&) = delete;
  // The stamps of the choices written so far, in the order written.
  const std::vector<std::string>& stamps() const { return stamps_; }

 private:
  friend void to_json(nlohmann::json& json, const BackendChoice& choice);
  BackendStampRecorder* outer_;
  std::vector<std::string> stamps_;
};

}  // namespace mvf
