#include "amdtdc/dashboard/http.hpp"

#include <arpa/inet.h>

#include <array>
#include <nlohmann/json.hpp>
#include <string_view>
#include <utility>

namespace amdtdc::dashboard {
namespace {

std::string_view Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

}  // namespace

const std::string& HttpRequest::Header(const std::string& name) const {
  static const std::string kAbsent;
  const auto it = headers.find(name);
  return it == headers.end() ? kAbsent : it->second;
}

std::string HttpRequest::Path() const { return target.substr(0, target.find('?')); }

std::optional<std::string> HttpRequest::Cookie(const std::string& name) const {
  std::string_view rest = Header("cookie");
  while (!rest.empty()) {
    const auto end = rest.find(';');
    const std::string_view pair = Trim(rest.substr(0, end));
    rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end + 1);
    const auto eq = pair.find('=');
    if (eq == std::string_view::npos || Trim(pair.substr(0, eq)) != name) continue;
    std::string_view value = Trim(pair.substr(eq + 1));
    // RFC 6265 allows a cookie-value in double quotes; the quotes are not part of the value.
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"') {
      value = value.substr(1, value.size() - 2);
    }
    return std::string(value);
  }
  return std::nullopt;
}

bool HttpRequest::FromLoopback() const {
  std::array<unsigned char, 16> bytes{};
  if (inet_pton(AF_INET, peer_address.c_str(), bytes.data()) == 1) return bytes[0] == 127;
  if (inet_pton(AF_INET6, peer_address.c_str(), bytes.data()) != 1) return false;
  constexpr std::array<unsigned char, 16> kLoopback6 = {0, 0, 0, 0, 0, 0, 0, 0,
                                                        0, 0, 0, 0, 0, 0, 0, 1};
  if (bytes == kLoopback6) return true;
  // ::ffff:127.x.y.z, as a dual-stack socket reports an IPv4 client.
  for (int i = 0; i < 10; ++i) {
    if (bytes[i] != 0) return false;
  }
  return bytes[10] == 0xFF && bytes[11] == 0xFF && bytes[12] == 127;
}

HttpResponse HttpResponse::Error(int status, const std::string& message) {
  const nlohmann::json body = {{"error", message}};
  return Json(status, body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

HttpResponse HttpResponse::Json(int status, std::string json_text) {
  HttpResponse r;
  r.status = status;
  r.content_type = "application/json";
  r.body = std::move(json_text);
  return r;
}

}  // namespace amdtdc::dashboard
