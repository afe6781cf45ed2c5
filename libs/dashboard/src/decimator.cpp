#include "amdtdc/dashboard/decimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "amdtdc/common/error.hpp"

namespace amdtdc::dashboard {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Timestamps come from outside: a source near the end of int64 must not wrap the deadline.
std::int64_t SaturatingAdd(std::int64_t a, std::int64_t b) {
  if (a > std::numeric_limits<std::int64_t>::max() - b) {
    return std::numeric_limits<std::int64_t>::max();
  }
  return a + b;
}

bool IsReserved(const std::string& name) {
  return name == "t_first_ns" || name == "t_last_ns" || name == "count";
}

}  // namespace

Decimator::Decimator(std::vector<std::string> field_names, std::int64_t min_interval_ns)
    : field_names_(std::move(field_names)), min_interval_ns_(min_interval_ns) {
  if (min_interval_ns_ <= 0) {
    throw InputError("dashboard decimator: min_interval_ns = " + std::to_string(min_interval_ns_) +
                     " must be > 0 (20000000 gives at most 50 windows per second)");
  }
  if (field_names_.empty()) {
    throw InputError("dashboard decimator: field_names is empty; give at least one field");
  }
  for (std::size_t i = 0; i < field_names_.size(); ++i) {
    const std::string& name = field_names_[i];
    const std::string where = "dashboard decimator: field_names[" + std::to_string(i) + "]";
    if (name.empty()) throw InputError(where + " is empty; every field needs a name");
    if (IsReserved(name)) {
      throw InputError(where + " = \"" + name +
                       "\" is reserved for the window itself (t_first_ns, t_last_ns, count); "
                       "rename the field");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (field_names_[j] == name) {
        throw InputError(where + " = \"" + name + "\" repeats field_names[" + std::to_string(j) +
                         "]; field names must be unique");
      }
    }
  }
  open_.fields.resize(field_names_.size());
  emitted_.fields.resize(field_names_.size());
}

bool Decimator::Add(std::int64_t t_ns, std::span<const double> values) noexcept {
  if (values.size() != field_names_.size()) {
    ++rejected_samples_;
    return false;
  }
  const bool restarted = have_previous_ && t_ns < previous_t_ns_;
  bool emitted = false;
  if (open_.count > 0 && (restarted || t_ns >= close_not_before_ns_)) {
    Close(t_ns);
    emitted = true;
  }
  // After a restart the old close times are in another epoch of the source's clock.
  if (restarted) have_last_close_ = false;
  if (open_.count == 0) Open(t_ns);
  Accumulate(t_ns, values);
  previous_t_ns_ = t_ns;
  have_previous_ = true;
  return emitted;
}

bool Decimator::Poll(std::int64_t now_ns) noexcept {
  if (open_.count == 0 || now_ns < close_not_before_ns_) return false;
  Close(now_ns);
  return true;
}

bool Decimator::Flush() noexcept {
  if (open_.count == 0) return false;
  std::swap(open_, emitted_);
  open_.count = 0;
  return true;
}

void Decimator::Open(std::int64_t t_ns) noexcept {
  open_.t_first_ns = t_ns;
  open_.t_last_ns = t_ns;
  open_.count = 0;
  for (FieldStats& f : open_.fields) f = FieldStats{kNaN, kNaN, kNaN, 0};
  const std::int64_t base = have_last_close_ ? std::max(t_ns, last_close_trigger_ns_) : t_ns;
  close_not_before_ns_ = SaturatingAdd(base, min_interval_ns_);
}

void Decimator::Accumulate(std::int64_t t_ns, std::span<const double> values) noexcept {
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    FieldStats& f = open_.fields[i];
    f.last = v;
    if (!std::isfinite(v)) {
      ++f.nan_count;
      continue;
    }
    // min/max are NaN until the window's first finite value.
    if (std::isnan(f.min) || v < f.min) f.min = v;
    if (std::isnan(f.max) || v > f.max) f.max = v;
  }
  open_.t_last_ns = t_ns;
  ++open_.count;
}

void Decimator::Close(std::int64_t trigger_ns) noexcept {
  // Both windows hold field_count() stats, so the swap moves no heap memory in or out.
  std::swap(open_, emitted_);
  open_.count = 0;
  last_close_trigger_ns_ = trigger_ns;
  have_last_close_ = true;
}

}  // namespace amdtdc::dashboard
