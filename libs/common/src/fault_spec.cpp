#include "amdtdc/common/fault_spec.hpp"

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

#include "amdtdc/common/error.hpp"

namespace amdtdc::fault {
namespace {

enum class Value : std::uint8_t { kNone, kOptionalNumber, kMilliseconds, kPercent };
enum class Duration : std::uint8_t { kNone, kRequired, kOptional };

/// One accepted form of the grammar.
struct Form {
  Target target;
  Kind kind;
  Value value;
  Duration duration;
  const char* form;     // as the user reads it
  const char* example;  // a valid spec of this form
};

constexpr Form kForms[] = {
    {Target::kController, Kind::kKill, Value::kNone, Duration::kNone, "controller:kill@T",
     "controller:kill@5"},
    {Target::kController, Kind::kStop, Value::kNone, Duration::kRequired, "controller:stop@T+D",
     "controller:stop@5+2"},
    {Target::kController, Kind::kRestart, Value::kNone, Duration::kNone, "controller:restart@T",
     "controller:restart@5"},
    {Target::kSensor, Kind::kDropout, Value::kNone, Duration::kRequired, "sensor:dropout@T+D",
     "sensor:dropout@5+0.5"},
    {Target::kSensor, Kind::kStuck, Value::kNone, Duration::kRequired, "sensor:stuck@T+D",
     "sensor:stuck@5+0.5"},
    {Target::kSensor, Kind::kNan, Value::kNone, Duration::kNone, "sensor:nan@T", "sensor:nan@5"},
    {Target::kSensor, Kind::kSpike, Value::kOptionalNumber, Duration::kNone, "sensor:spike[=X]@T",
     "sensor:spike=10@5"},
    {Target::kSensor, Kind::kStop, Value::kNone, Duration::kRequired, "sensor:stop@T+D",
     "sensor:stop@5+0.03"},
    {Target::kCommand, Kind::kDelay, Value::kMilliseconds, Duration::kRequired,
     "command:delay=Xms@T+D", "command:delay=5ms@5+2"},
    {Target::kCommand, Kind::kDrop, Value::kPercent, Duration::kRequired, "command:drop=P%@T+D",
     "command:drop=10%@5+2"},
    {Target::kCommand, Kind::kCorrupt, Value::kNone, Duration::kOptional, "command:corrupt@T[+D]",
     "command:corrupt@5"},
    {Target::kPlant, Kind::kKill, Value::kNone, Duration::kNone, "plant:kill@T", "plant:kill@5"},
    {Target::kPlant, Kind::kStop, Value::kNone, Duration::kRequired, "plant:stop@T+D",
     "plant:stop@5+0.03"},
    {Target::kSupervisor, Kind::kKill, Value::kNone, Duration::kNone, "supervisor:kill@T",
     "supervisor:kill@5"},
    {Target::kSupervisor, Kind::kRestart, Value::kNone, Duration::kNone, "supervisor:restart@T",
     "supervisor:restart@5"},
    {Target::kSupervisor, Kind::kStop, Value::kNone, Duration::kRequired, "supervisor:stop@T+D",
     "supervisor:stop@5+0.5"},
    {Target::kWind, Kind::kKill, Value::kNone, Duration::kNone, "wind:kill@T", "wind:kill@5"},
    {Target::kWind, Kind::kStop, Value::kNone, Duration::kRequired, "wind:stop@T+D",
     "wind:stop@5+0.5"},
};

constexpr Target kTargets[] = {Target::kController, Target::kSensor,     Target::kCommand,
                               Target::kPlant,      Target::kSupervisor, Target::kWind};

constexpr double kDefaultSpikeMps2 = 10.0;

std::string Forms(std::optional<Target> only) {
  std::string out;
  for (const Form& f : kForms) {
    if (only && f.target != *only) continue;
    if (!out.empty()) out += ", ";
    out += f.form;
  }
  return out;
}

std::string AllForms() {
  return "accepted forms: " + Forms(std::nullopt) +
         " (T, D in simulated seconds, T >= 0, D > 0; spike X in m/s², default 10)";
}

/// The whole of `text` as a number (std::from_chars: no spaces, no leading '+').
std::optional<double> Number(std::string_view text) {
  double v = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
  return v;
}

/// The '+' that starts "+D", skipping the sign of an exponent ("1e+3").
std::size_t DurationSign(std::string_view when) {
  for (std::size_t i = 0; i < when.size(); ++i) {
    if (when[i] == '+' && (i == 0 || (when[i - 1] != 'e' && when[i - 1] != 'E'))) return i;
  }
  return std::string_view::npos;
}

class Parser {
 public:
  explicit Parser(const std::string& text) : text_(text) {}

  FaultSpec Parse() {
    FaultSpec spec;
    spec.text = text_;
    const std::string_view all(text_);
    const std::size_t colon = all.find(':');
    if (colon == std::string_view::npos) Fail("expected TARGET:KIND[=VALUE]@T[+D]; " + AllForms());
    const std::string_view target = all.substr(0, colon);
    const std::optional<Target> t = FindTarget(target);
    if (!t) Fail("unknown target '" + std::string(target) + "'; " + AllForms());
    spec.target = *t;

    const std::string_view rest = all.substr(colon + 1);
    const std::size_t at = rest.find('@');
    const std::string_view kind_value = rest.substr(0, at);
    const std::size_t eq = kind_value.find('=');
    const std::string_view kind = kind_value.substr(0, eq);
    const Form& form = FindForm(spec.target, kind);
    spec.kind = form.kind;
    example_ = form.example;

    if (eq == std::string_view::npos) {
      spec.value = NoValue(form);
    } else {
      spec.value = ParseValue(form, kind_value.substr(eq + 1));
    }
    if (at == std::string_view::npos) {
      Fail("missing @T (when, in simulated seconds since the loop started), e.g. " + example_);
    }
    ParseWhen(form, rest.substr(at + 1), spec);
    return spec;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError("--fault '" + text_ + "': " + what);
  }
  [[noreturn]] void FailEg(const std::string& what) const { Fail(what + ", e.g. " + example_); }

  static std::optional<Target> FindTarget(std::string_view name) {
    for (Target t : kTargets) {
      if (name == TargetName(t)) return t;
    }
    return std::nullopt;
  }

  const Form& FindForm(Target target, std::string_view kind) const {
    for (const Form& f : kForms) {
      if (f.target == target && kind == KindName(f.kind)) return f;
    }
    Fail(std::string(TargetName(target)) + " has no fault '" + std::string(kind) +
         "'; it accepts " + Forms(target));
  }

  double NoValue(const Form& form) const {
    switch (form.value) {
      case Value::kNone:
        return 0;
      case Value::kOptionalNumber:
        return kDefaultSpikeMps2;
      case Value::kMilliseconds:
        FailEg("the delay needs a value in ms");
      case Value::kPercent:
        FailEg("the drop needs a value in %");
    }
    return 0;
  }

  double ParseValue(const Form& form, std::string_view text) const {
    const std::string name = KindName(form.kind);
    const std::string quoted = "'" + std::string(text) + "'";
    switch (form.value) {
      case Value::kNone:
        FailEg(name + " takes no value");
      case Value::kOptionalNumber: {
        const std::optional<double> x = Number(text);
        if (!x) FailEg("the spike value " + quoted + " is not a number (m/s²)");
        if (!std::isfinite(*x) || *x == 0) {
          FailEg("the spike value " + quoted + " must be finite and non-zero (m/s²)");
        }
        return *x;
      }
      case Value::kMilliseconds: {
        if (!text.ends_with("ms")) FailEg("the delay value needs the unit ms");
        const std::optional<double> x = Number(text.substr(0, text.size() - 2));
        if (!x) FailEg("the delay value " + quoted + " is not a number of ms");
        if (!std::isfinite(*x) || *x <= 0) FailEg("the delay value " + quoted + " must be > 0 ms");
        return *x;
      }
      case Value::kPercent: {
        if (!text.ends_with("%")) FailEg("the drop value needs a % sign");
        const std::optional<double> x = Number(text.substr(0, text.size() - 1));
        if (!x) FailEg("the drop value " + quoted + " is not a percentage");
        if (!(*x > 0 && *x <= 100)) FailEg("the drop value " + quoted + " must be in (0, 100] %");
        return *x;
      }
    }
    return 0;
  }

  void ParseWhen(const Form& form, std::string_view when, FaultSpec& spec) const {
    const std::size_t plus = DurationSign(when);
    const std::string_view t = when.substr(0, plus);
    const std::optional<double> at = Number(t);
    if (!at) FailEg("the time '" + std::string(t) + "' after @ is not a number of seconds");
    if (!std::isfinite(*at) || *at < 0) {
      FailEg("the time '" + std::string(t) + "' after @ must be >= 0 s");
    }
    spec.at_s = *at;

    const std::string name = KindName(form.kind);
    if (plus == std::string_view::npos) {
      if (form.duration == Duration::kRequired) {
        FailEg(name + " needs a duration +D in seconds");
      }
      return;
    }
    if (form.duration == Duration::kNone) FailEg(name + " takes no duration +D");
    const std::string_view d = when.substr(plus + 1);
    const std::optional<double> duration = Number(d);
    if (!duration)
      FailEg("the duration '" + std::string(d) + "' after + is not a number of seconds");
    if (!std::isfinite(*duration) || *duration <= 0) {
      FailEg("the duration '" + std::string(d) + "' after + must be > 0 s");
    }
    spec.duration_s = *duration;
  }

  const std::string& text_;
  std::string example_;
};

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

bool FaultSpec::process() const {
  return kind == Kind::kKill || kind == Kind::kStop || kind == Kind::kRestart;
}

bool FaultSpec::message() const { return !process(); }

const char* TargetName(Target target) {
  switch (target) {
    case Target::kController:
      return "controller";
    case Target::kSensor:
      return "sensor";
    case Target::kCommand:
      return "command";
    case Target::kPlant:
      return "plant";
    case Target::kSupervisor:
      return "supervisor";
    case Target::kWind:
      return "wind";
  }
  return "?";
}

const char* KindName(Kind kind) {
  switch (kind) {
    case Kind::kKill:
      return "kill";
    case Kind::kStop:
      return "stop";
    case Kind::kRestart:
      return "restart";
    case Kind::kDropout:
      return "dropout";
    case Kind::kStuck:
      return "stuck";
    case Kind::kNan:
      return "nan";
    case Kind::kSpike:
      return "spike";
    case Kind::kDelay:
      return "delay";
    case Kind::kDrop:
      return "drop";
    case Kind::kCorrupt:
      return "corrupt";
  }
  return "?";
}

FaultSpec ParseFaultSpec(const std::string& text) { return Parser(text).Parse(); }

std::vector<FaultSpec> ParseFaultList(const std::string& list) {
  std::vector<FaultSpec> specs;
  std::string_view rest(list);
  while (true) {
    const std::size_t semi = rest.find(';');
    const std::string_view item = Trim(rest.substr(0, semi));
    if (!item.empty()) specs.push_back(ParseFaultSpec(std::string(item)));
    if (semi == std::string_view::npos) break;
    rest.remove_prefix(semi + 1);
  }
  return specs;
}

std::string FormatFaultList(const std::vector<FaultSpec>& specs) {
  std::string out;
  for (const FaultSpec& s : specs) {
    if (!out.empty()) out += ';';
    out += s.text;
  }
  return out;
}

}  // namespace amdtdc::fault
