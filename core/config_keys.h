// A registry of named config keys ("section.key") for one config struct. Every layer's config
// (scenario, training, league, tuning) is described this way, so the CLI can list keys in
// --help, read them from INI files or flags, reject unknown keys and write them back out.
// Parsing is strict: the whole value must parse, numbers must be finite.
#pragma once

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/ini.h"
#include "core/text.h"

namespace uavarena {

// A value as config files write it now: a number in round_trip_text's form (files from
// older writers gave 17 significant digits, "0.050000000000000003"), other text as it is.
inline std::string canonical_config_value(const std::string& value) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v)) return value;
  return round_trip_text(v);
}

// How a validator names a bad value: "config key 'KEY': WHAT".
inline std::string config_key_error(const std::string& key, const std::string& what) {
  return "config key '" + key + "': " + what;
}

template <typename Config>
class KeyRegistry {
 public:
  using ConfigType = Config;
  struct Key {
    std::string name;  // "section.key"
    std::string unit;  // "m", "s", "dBm", "" for dimensionless
    std::string doc;   // one line for --help and docs/model.md
    std::function<std::string(const Config&)> get;
    // Returns an error message (without the key name) or nothing on success.
    std::function<std::optional<std::string>(Config&, const std::string&)> set;
  };

  // Registers a field; `field` maps a config to a reference to the member.
  template <typename Field>
  void add(std::string name, Field& (*field)(Config&), std::string unit, std::string doc) {
    Key key;
    key.name = std::move(name);
    key.unit = std::move(unit);
    key.doc = std::move(doc);
    key.get = [field](const Config& c) { return format(field(const_cast<Config&>(c))); };
    key.set = [field](Config& c, const std::string& text) -> std::optional<std::string> {
      return parse(text, field(c));
    };
    keys_.push_back(std::move(key));
  }

  const std::vector<Key>& keys() const { return keys_; }

  const Key* find(const std::string& name) const {
    for (const Key& k : keys_)
      if (k.name == name) return &k;
    return nullptr;
  }

  // Sets one key. Returns an error message naming the key, or nothing.
  std::optional<std::string> set(Config& config, const std::string& name,
                                 const std::string& value) const {
    const Key* key = find(name);
    if (!key) return "unknown config key '" + name + "'";
    if (auto err = key->set(config, value))
      return "config key '" + name + "': " + *err + " (got '" + value + "')";
    return std::nullopt;
  }

  // Every key with its value, in registration order: what to_ini writes.
  std::vector<std::pair<std::string, std::string>> entries(const Config& config) const {
    std::vector<std::pair<std::string, std::string>> out;
    for (const Key& k : keys_) out.emplace_back(k.name, k.get(config));
    return out;
  }

  // A validator's message with the values of the keys it names, so that a rule between keys
  // says what both are: "config key 'train.eval_every': must be a positive multiple of
  // train.checkpoint_every (train.eval_every = 500, train.checkpoint_every = 300)". A message
  // that already gives the value ("(got ...") is left as it is.
  std::string with_values(const std::string& message, const Config& config) const {
    if (message.find("(got ") != std::string::npos) return message;
    std::string values;
    for (const Key& k : keys_) {
      const size_t at = message.find(k.name);
      if (at == std::string::npos) continue;
      const size_t after = at + k.name.size();  // a whole name, not the head of a longer one
      if (after < message.size() &&
          (std::isalnum(static_cast<unsigned char>(message[after])) || message[after] == '_'))
        continue;
      values += (values.empty() ? "" : ", ") + k.name + " = " + k.get(config);
    }
    return values.empty() ? message : message + " (" + values + ")";
  }

  // All keys as "key = value" lines under their [section]: a valid INI file (core/ini.h).
  std::string to_ini(const Config& config) const { return format_ini(entries(config)); }

 private:
  static std::string format(double v) { return round_trip_text(v); }
  static std::string format(int v) { return std::to_string(v); }
  static std::string format(long long v) { return std::to_string(v); }
  static std::string format(long v) { return std::to_string(v); }
  static std::string format(bool v) { return v ? "true" : "false"; }
  static std::string format(const std::string& v) { return v; }

  static std::optional<std::string> parse(const std::string& text, double& out) {
    char* end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size()) return "not a number";
    if (!std::isfinite(v)) return "must be finite";
    out = v;
    return std::nullopt;
  }
  static std::optional<std::string> parse(const std::string& text, long long& out) {
    char* end = nullptr;
    long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size()) return "not an integer";
    out = v;
    return std::nullopt;
  }
  static std::optional<std::string> parse(const std::string& text, long& out) {
    long long v = 0;
    if (auto err = parse(text, v)) return err;
    out = static_cast<long>(v);
    return std::nullopt;
  }
  static std::optional<std::string> parse(const std::string& text, unsigned long& out) {
    if (!text.empty() && text[0] == '-') return "must not be negative";
    char* end = nullptr;
    unsigned long long v = std::strtoull(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size()) return "not an unsigned integer";
    out = static_cast<unsigned long>(v);
    return std::nullopt;
  }
  static std::string format(unsigned long v) { return std::to_string(v); }
  static std::optional<std::string> parse(const std::string& text, int& out) {
    long long v = 0;
    if (auto err = parse(text, v)) return err;
    if (v < -2147483647LL || v > 2147483647LL) return "out of range";
    out = static_cast<int>(v);
    return std::nullopt;
  }
  static std::optional<std::string> parse(const std::string& text, bool& out) {
    if (text == "true" || text == "1" || text == "yes" || text == "on") {
      out = true;
    } else if (text == "false" || text == "0" || text == "no" || text == "off") {
      out = false;
    } else {
      return "not a boolean (true/false)";
    }
    return std::nullopt;
  }
  static std::optional<std::string> parse(const std::string& text, std::string& out) {
    out = text;
    return std::nullopt;
  }

  std::vector<Key> keys_;
};

}  // namespace uavarena

// Registers member `field` of the registry's config (a KeyRegistry named `reg`) as config key
// `key`, with its unit and one line of doc: the one way every config struct declares its keys.
#define UAVARENA_CONFIG_KEY(reg, key, field, unit, doc)                               \
  (reg).add(                                                                          \
      key,                                                                            \
      +[](typename std::remove_reference_t<decltype(reg)>::ConfigType & c) -> auto& { \
        return c.field;                                                               \
      },                                                                              \
      unit, doc)
