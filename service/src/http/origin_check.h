// Keeping web pages of other sites from driving the daemon through a user's browser. A daemon
// without a token (loopback only) trusts whoever can reach it, and a browser can reach it from any
// page: a cross-site POST needs no preflight when it is a "simple" request, and DNS rebinding lets a
// page of evil.example read from 127.0.0.1 under its own name. Two checks close both:
// - a request whose Origin header names another origin than its Host is refused (browsers send
//   Origin with every cross-origin request and with same-origin POSTs; command-line clients send
//   none);
// - a daemon without a token answers only requests addressed to a loopback name (localhost,
//   127.0.0.0/8, [::1]), which a rebound name is not.
#pragma once

#include <string>

namespace pdsfem::service {

// True when `origin` (the Origin header, absent: empty) is absent or is http://HOST for this
// request's Host header.
bool same_origin(const std::string& origin, const std::string& host);

// True for a Host header that names the loopback interface: localhost, 127.x.y.z or [::1], with or
// without a port.
bool is_loopback_host(const std::string& host);

}  // namespace pdsfem::service
