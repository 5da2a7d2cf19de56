// The connection layer of the daemon's HTTP server (see http_server.h).
#include "http/http_server.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <functional>
#include <optional>
#include <thread>
#include <vector>

#include "http/request_text.h"

namespace pdsfem::service {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_until(Clock::time_point t) { return std::chrono::duration<double>(t - Clock::now()).count(); }

// A task queue whose threads start on demand, one a waiting task, up to `max`: a connection
// holds its thread while it is open, so a fixed pool would let slow clients starve the rest.
class GrowingPool : public httplib::TaskQueue {
 public:
  explicit GrowingPool(std::size_t max) : max_(max) {}
  ~GrowingPool() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    std::lock_guard lock(mutex_);
    jobs_.push_back(std::move(fn));
    if (jobs_.size() > idle_ && threads_.size() < max_) threads_.emplace_back([this] { work(); });
    cond_.notify_one();
  }

  void shutdown() override {
    {
      std::lock_guard lock(mutex_);
      if (shut_) return;
      shut_ = true;
    }
    cond_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

 private:
  void work() {
    while (true) {
      std::function<void()> fn;
      {
        std::unique_lock lock(mutex_);
        ++idle_;
        cond_.wait(lock, [this] { return shut_ || !jobs_.empty(); });
        --idle_;
        if (jobs_.empty()) return;
        fn = std::move(jobs_.front());
        jobs_.pop_front();
      }
      fn();
    }
  }

  std::size_t max_, idle_ = 0;
  bool shut_ = false;
  std::deque<std::function<void()>> jobs_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable cond_;
};

// The numeric address and port of one end of a socket: `which` is getpeername or getsockname.
std::string socket_address(int sock, int& port, int (*which)(int, sockaddr*, socklen_t*)) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  port = -1;
  if (which(sock, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return {};
  char host[NI_MAXHOST] = {}, serv[NI_MAXSERV] = {};
  if (::getnameinfo(reinterpret_cast<sockaddr*>(&addr), len, host, sizeof host, serv, sizeof serv,
                    NI_NUMERICHOST | NI_NUMERICSERV) != 0)
    return {};
  port = std::atoi(serv);
  return host;
}

std::string peer_address(int sock, int& port) { return socket_address(sock, port, ::getpeername); }

std::string local_address(int sock, int& port) { return socket_address(sock, port, ::getsockname); }

bool is_tchar(unsigned char c) { return std::isalnum(c) || std::strchr("!#$%&'*+-.^_`|~", c) != nullptr; }

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string error_body(const std::string& code, const std::string& message) {
  // Only fixed ASCII text reaches here; no user bytes.
  return "{\"error\":{\"code\":\"" + code + "\",\"message\":\"" + message + "\",\"field\":null}}";
}

const char* reason_of(int status) {
  switch (status) {
    case 400:
      return "Bad Request";
    case 408:
      return "Request Timeout";
    case 413:
      return "Payload Too Large";
    case 417:
      return "Expectation Failed";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    default:
      return "Error";
  }
}

// One connection: the bytes read from the socket, the request being served (checked and
// re-framed) and the response being written. It is the httplib::Stream that httplib reads the
// request from and writes the response to.
class Connection : public httplib::Stream {
 public:
  Connection(int sock, const ConnectionLimits& limits, const DaemonServer& server)
      : sock_(sock), limits_(limits), server_(server) {
    remote_ = peer_address(sock, remote_port_);
    local_ = local_address(sock, local_port_);
  }

  // httplib::Stream: reads come from the checked request only.
  bool is_readable() const override { return pos_ < request_.size(); }
  bool is_writable() const override { return !broken_; }
  ssize_t read(char* ptr, std::size_t size) override {
    if (pos_ >= request_.size()) return -1;
    std::size_t n = std::min(size, request_.size() - pos_);
    std::memcpy(ptr, request_.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, std::size_t size) override {
    if (broken_) return -1;
    out_.append(ptr, size);
    wrote_ = true;
    if (out_.size() >= 64 * 1024 && !flush()) return -1;
    return static_cast<ssize_t>(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = remote_;
    port = remote_port_;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = local_;
    port = local_port_;
  }
  socket_t socket() const override { return sock_; }

  const std::string& remote() const { return remote_; }
  bool wrote() const { return wrote_; }

  bool flush() {
    std::size_t sent = 0;
    auto deadline = Clock::now() +
                    std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limits_.write_timeout));
    while (sent < out_.size() && !broken_) {
      ssize_t n = ::send(sock_, out_.data() + sent, out_.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        broken_ = true;
        break;
      }
      double left = seconds_until(deadline);
      pollfd p{sock_, POLLOUT, 0};
      if (left <= 0 || ::poll(&p, 1, static_cast<int>(std::min(left, 0.5) * 1000) + 1) < 0) broken_ = true;
    }
    out_.clear();
    return !broken_;
  }

  // Waits for the first byte of a request: true when one is there.
  bool wait_for_request(double seconds) {
    if (!in_.empty()) return true;
    auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    while (!server_.stopping()) {
      double left = seconds_until(deadline);
      if (left <= 0) return false;
      pollfd p{sock_, POLLIN, 0};
      int r = ::poll(&p, 1, static_cast<int>(std::min(left, 0.1) * 1000) + 1);
      if (r < 0 && errno != EINTR) return false;
      if (r > 0) return fill(deadline) > 0;
    }
    return false;
  }

  enum class Read { kOk, kClosed, kRejected };

  // Reads and checks one request, head and body, within the deadline. On kRejected, status_ and
  // message_ say why (the caller answers and closes).
  Read read_request() {
    request_.clear();
    pos_ = 0;
    wrote_ = false;
    deadline_ = Clock::now() +
                std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limits_.request_deadline));
    std::size_t end = 0, scanned = 0;
    while ((end = in_.find("\r\n\r\n")) == std::string::npos) {
      if (in_.size() > limits_.max_head_bytes) return reject(431, "head_too_large", "the request head is too large");
      for (; scanned < in_.size(); ++scanned) {  // a bare LF would leave us waiting for a CRLF CRLF
        if (in_[scanned] == '\n' && (scanned == 0 || in_[scanned - 1] != '\r'))
          return reject(400, "bad_request", "a bare LF in the request head");
      }
      ssize_t n = fill(deadline_);
      if (n == 0) return in_.empty() ? Read::kClosed : reject(400, "bad_request", "the request ended in its head");
      if (n < 0) return reject(408, "request_timeout", "the request did not arrive within the deadline");
    }
    if (end + 4 > limits_.max_head_bytes) return reject(431, "head_too_large", "the request head is too large");
    std::string head = in_.substr(0, end + 2);  // lines, each ending CRLF
    in_.erase(0, end + 4);
    Read r = check_head(head);
    if (r != Read::kOk) return r;
    return read_body();
  }

  Read reject(int status, const std::string& code, const std::string& message) {
    status_ = status;
    code_ = code;
    message_ = message;
    return Read::kRejected;
  }

  // Answers a rejected request, then closes gently (so the client reads the answer).
  void answer_and_close(int status, const std::string& code, const std::string& message) {
    std::string body = error_body(code, message);
    std::string head = "HTTP/1.1 " + std::to_string(status) + " " + reason_of(status) +
                       "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
                       "\r\nConnection: close\r\n";
    if (status == 503) head += "Retry-After: 1\r\n";
    out_ += head + "\r\n" + body;
    flush();
    linger_close();
  }
  void answer_rejection() { answer_and_close(status_, code_, message_); }

  void linger_close() {
    ::shutdown(sock_, SHUT_WR);
    auto until = Clock::now() + std::chrono::milliseconds(200);
    char buffer[16384];
    std::size_t drained = 0;
    while (drained < (1 << 20)) {
      double left = seconds_until(until);
      pollfd p{sock_, POLLIN, 0};
      if (left <= 0 || ::poll(&p, 1, static_cast<int>(left * 1000) + 1) <= 0) break;
      ssize_t n = ::recv(sock_, buffer, sizeof buffer, MSG_DONTWAIT);
      if (n <= 0) break;
      drained += static_cast<std::size_t>(n);
    }
  }

 private:
  // Reads more bytes into in_ before `deadline`: the count, 0 at end of stream, -1 on timeout/error.
  ssize_t fill(Clock::time_point deadline) {
    char buffer[16384];
    while (true) {
      double left = seconds_until(deadline);
      if (left <= 0 || server_.stopping()) return -1;
      pollfd p{sock_, POLLIN, 0};
      int r = ::poll(&p, 1, static_cast<int>(std::min(left, 0.1) * 1000) + 1);
      if (r < 0 && errno != EINTR) return -1;
      if (r <= 0) continue;
      ssize_t n = ::recv(sock_, buffer, sizeof buffer, MSG_DONTWAIT);
      if (n > 0) {
        in_.append(buffer, static_cast<std::size_t>(n));
        return n;
      }
      if (n == 0) return 0;
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
    }
  }

  Read check_head(const std::string& head) {
    // Every byte: visible ASCII, space, HTAB, or CRLF line ends; UTF-8 checked in values below.
    for (std::size_t i = 0; i < head.size(); ++i) {
      unsigned char c = static_cast<unsigned char>(head[i]);
      if (c == '\r') {
        if (i + 1 >= head.size() || head[i + 1] != '\n')
          return reject(400, "bad_request", "a bare CR in the request head");
        ++i;
        continue;
      }
      if (c == '\n') return reject(400, "bad_request", "a bare LF in the request head");
      if ((c < 0x20 && c != '\t') || c == 0x7f)
        return reject(400, "bad_request", "a control character (NUL included) in the request head");
    }
    std::size_t eol = head.find("\r\n");
    std::string line = head.substr(0, eol);
    std::size_t sp1 = line.find(' '), sp2 = sp1 == std::string::npos ? sp1 : line.find(' ', sp1 + 1);
    if (sp1 == std::string::npos || sp2 == std::string::npos || line.find(' ', sp2 + 1) != std::string::npos)
      return reject(400, "bad_request", "the request line is not METHOD TARGET VERSION");
    std::string method = line.substr(0, sp1), target = line.substr(sp1 + 1, sp2 - sp1 - 1),
                version = line.substr(sp2 + 1);
    if (method.empty()) return reject(400, "bad_request", "the request line has no method");
    for (unsigned char c : method) {
      if (!is_tchar(c)) return reject(400, "bad_request", "the method is not a token");
    }
    if (target.empty() || target[0] != '/') return reject(400, "bad_request", "the target must be an absolute path");
    for (unsigned char c : target) {
      if (c <= 0x20 || c >= 0x7f)
        return reject(400, "bad_request", "the target holds bytes that must be percent-encoded");
    }
    if (version != "HTTP/1.1" && version != "HTTP/1.0")
      return reject(400, "bad_request", "the version must be HTTP/1.1 or HTTP/1.0");

    std::string out = line + "\r\n";
    content_length_ = -1;
    chunked_ = false;
    expect_continue_ = false;
    int headers = 0, lengths = 0, encodings = 0, hosts = 0, ranges = 0;
    std::string range;
    for (std::size_t at = eol + 2; at < head.size();) {
      std::size_t next = head.find("\r\n", at);
      std::string h = head.substr(at, next - at);
      at = next + 2;
      if (++headers > limits_.max_headers) return reject(431, "head_too_large", "too many header fields");
      if (h.empty()) continue;
      if (h[0] == ' ' || h[0] == '\t') return reject(400, "bad_request", "a folded header line (obs-fold)");
      std::size_t colon = h.find(':');
      if (colon == std::string::npos || colon == 0) return reject(400, "bad_request", "a header line without a name");
      std::string name = h.substr(0, colon);
      for (unsigned char c : name) {
        if (!is_tchar(c)) return reject(400, "bad_request", "a header name that is not a token");
      }
      std::string value = h.substr(colon + 1);
      while (!value.empty() && (value.front() == ' ' || value.front() == '\t')) value.erase(0, 1);
      while (!value.empty() && (value.back() == ' ' || value.back() == '\t')) value.pop_back();
      if (!valid_utf8(value) || has_control(value))
        return reject(400, "bad_header", "a header value that is not UTF-8 text without control characters");
      std::string key = lower(name);
      if (key == "content-length") {
        ++lengths;
        std::optional<std::int64_t> n = parse_decimal(value, 0, INT64_C(999999999999999999));
        if (!n) return reject(400, "bad_request", "Content-Length is not a decimal number");
        content_length_ = *n;
        continue;  // written again below, once
      }
      if (key == "transfer-encoding") {
        ++encodings;
        if (lower(value) != "chunked") return reject(400, "bad_request", "the only transfer coding taken is chunked");
        chunked_ = true;
        continue;  // the body is de-chunked here
      }
      if (key == "expect") {
        if (lower(value) != "100-continue")
          return reject(417, "expectation_failed", "the only expectation taken is 100-continue");
        expect_continue_ = true;
        continue;  // answered here
      }
      if (key == "range") {
        ++ranges;
        range = value;
        continue;
      }
      if (key == lower(kRangeHeader)) continue;
      if (key == "host") ++hosts;
      out += name + ": " + value + "\r\n";
    }
    if (lengths > 1) return reject(400, "bad_request", "Content-Length is given more than once");
    if (encodings > 1) return reject(400, "bad_request", "Transfer-Encoding is given more than once");
    if (lengths && encodings) return reject(400, "bad_request", "both Content-Length and Transfer-Encoding");
    if (hosts > 1) return reject(400, "bad_request", "Host is given more than once");
    if (ranges == 1) out += std::string(kRangeHeader) + ": " + range + "\r\n";
    head_ = out;
    return Read::kOk;
  }

  Read read_body() {
    std::size_t limit = limits_.max_body_bytes;
    if (content_length_ > 0 && static_cast<std::uint64_t>(content_length_) > limit)
      return reject(413, "body_too_large", "the request body is larger than the daemon accepts");
    if ((content_length_ > 0 || chunked_) && expect_continue_) {
      out_ += "HTTP/1.1 100 Continue\r\n\r\n";
      if (!flush()) return Read::kClosed;
    }
    std::string body;
    if (content_length_ > 0) {
      std::size_t n = static_cast<std::size_t>(content_length_);
      while (in_.size() < n) {
        ssize_t got = fill(deadline_);
        if (got == 0) return reject(400, "bad_request", "the body ended before its Content-Length");
        if (got < 0) return reject(408, "request_timeout", "the request did not arrive within the deadline");
      }
      body = in_.substr(0, n);
      in_.erase(0, n);
    } else if (chunked_) {
      Read r = read_chunked(body, limit);
      if (r != Read::kOk) return r;
    }
    request_ = head_;
    if (content_length_ >= 0 || chunked_) request_ += "Content-Length: " + std::to_string(body.size()) + "\r\n";
    request_ += "\r\n";
    request_ += body;
    pos_ = 0;
    return Read::kOk;
  }

  // A line of the chunked framing, at most `max` bytes, without its CRLF.
  Read chunk_line(std::string& line, std::size_t max) {
    std::size_t eol;
    while ((eol = in_.find("\r\n")) == std::string::npos) {
      if (in_.size() > max) return reject(400, "bad_request", "a chunk header or trailer line is too long");
      ssize_t got = fill(deadline_);
      if (got == 0) return reject(400, "bad_request", "the chunked body ended early");
      if (got < 0) return reject(408, "request_timeout", "the request did not arrive within the deadline");
    }
    if (eol > max) return reject(400, "bad_request", "a chunk header or trailer line is too long");
    line = in_.substr(0, eol);
    in_.erase(0, eol + 2);
    return Read::kOk;
  }

  Read read_chunked(std::string& body, std::size_t limit) {
    std::string line;
    while (true) {
      Read r = chunk_line(line, 1024);
      if (r != Read::kOk) return r;
      std::string size_text = line.substr(0, line.find(';'));
      while (!size_text.empty() && (size_text.back() == ' ' || size_text.back() == '\t')) size_text.pop_back();
      if (size_text.empty() || size_text.size() > 8) return reject(400, "bad_request", "a bad chunk size");
      std::size_t size = 0;
      for (char c : size_text) {
        if (!std::isxdigit(static_cast<unsigned char>(c))) return reject(400, "bad_request", "a bad chunk size");
        size = size * 16 + static_cast<std::size_t>(
                               std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : std::tolower(c) - 'a' + 10);
      }
      if (size == 0) break;
      if (body.size() + size > limit)
        return reject(413, "body_too_large", "the request body is larger than the daemon accepts");
      while (in_.size() < size + 2) {
        ssize_t got = fill(deadline_);
        if (got == 0) return reject(400, "bad_request", "the chunked body ended early");
        if (got < 0) return reject(408, "request_timeout", "the request did not arrive within the deadline");
      }
      if (in_.compare(size, 2, "\r\n") != 0) return reject(400, "bad_request", "a chunk does not end with CRLF");
      body.append(in_, 0, size);
      in_.erase(0, size + 2);
    }
    for (int trailers = 0;; ++trailers) {  // trailer fields are read and dropped
      if (trailers > limits_.max_headers) return reject(431, "head_too_large", "too many trailer fields");
      Read r = chunk_line(line, 8192);
      if (r != Read::kOk) return r;
      if (line.empty()) return Read::kOk;
    }
  }

  int sock_;
  const ConnectionLimits& limits_;
  const DaemonServer& server_;
  std::string remote_, local_;
  int remote_port_ = -1, local_port_ = -1;
  std::string in_;       // read from the socket, not yet part of a request
  std::string head_;     // the checked head being built
  std::string request_;  // the checked request that httplib reads
  std::size_t pos_ = 0;
  std::string out_;
  bool broken_ = false, wrote_ = false;
  std::int64_t content_length_ = -1;
  bool chunked_ = false, expect_continue_ = false;
  Clock::time_point deadline_{};
  int status_ = 0;
  std::string code_, message_;
};

std::atomic<std::int64_t> next_incident{1};

}  // namespace

DaemonServer::DaemonServer(ConnectionLimits limits) : limits_(limits) {
  std::size_t threads = static_cast<std::size_t>(limits_.max_connections) + 64;
  new_task_queue = [threads] { return new GrowingPool(threads); };
  set_tcp_nodelay(true);
  set_payload_max_length(limits_.max_body_bytes);
  // SO_REUSEADDR only (a restart may bind over TIME_WAIT); never SO_REUSEPORT, which would let a
  // second daemon listen on the same port and take half of the connections.
  set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
}

bool DaemonServer::bind(const std::string& host, int port, std::string& error) {
  // A probe bind first, for the reason (httplib reports only failure).
  addrinfo hints{}, *found = nullptr;
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found);
  if (rc != 0) {
    error = std::string("cannot resolve the address: ") + gai_strerror(rc);
    return false;
  }
  int probe = ::socket(found->ai_family, found->ai_socktype | SOCK_CLOEXEC, found->ai_protocol);
  int yes = 1;
  if (probe >= 0) ::setsockopt(probe, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  bool bound = probe >= 0 && ::bind(probe, found->ai_addr, found->ai_addrlen) == 0 && ::listen(probe, 1) == 0;
  int err = errno;
  if (probe >= 0) ::close(probe);
  ::freeaddrinfo(found);
  if (!bound) {
    error = std::strerror(err);
    if (err == EADDRINUSE) error += " (another daemon or program listens on this port)";
    return false;
  }
  if (!bind_to_port(host, port)) {
    error = "the port was taken while starting";
    return false;
  }
  ::listen(svr_sock_, limits_.backlog);  // Linux resizes the queue of a listening socket
  return true;
}

bool DaemonServer::admit(const std::string& client) {
  std::lock_guard lock(mutex_);
  if (open_ >= limits_.max_connections || per_client_[client] >= limits_.max_per_client) return false;
  ++open_;
  ++per_client_[client];
  return true;
}

void DaemonServer::release(const std::string& client) {
  std::lock_guard lock(mutex_);
  --open_;
  if (--per_client_[client] <= 0) per_client_.erase(client);
}

bool DaemonServer::process_and_close_socket(socket_t sock) {
  int yes = 1;
  ::setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
  Connection c(sock, limits_, *this);
  try {
    if (!admit(c.remote())) {
      c.answer_and_close(503, "too_many_connections", "too many open connections; retry later");
    } else {
      struct Release {
        DaemonServer& s;
        const std::string& client;
        ~Release() { s.release(client); }
      } release{*this, c.remote()};
      for (int n = 0; n < limits_.keep_alive_requests; ++n) {
        if (!c.wait_for_request(n == 0 ? limits_.request_deadline : limits_.keep_alive_seconds)) break;
        Connection::Read r = c.read_request();
        if (r == Connection::Read::kClosed) break;
        if (r == Connection::Read::kRejected) {
          c.answer_rejection();
          break;
        }
        bool close = n + 1 == limits_.keep_alive_requests || stopping();
        bool closed = false, ok = false;
        try {
          ok = process_request(c, close, closed, nullptr);
        } catch (const std::exception& e) {
          std::int64_t id = next_incident++;
          std::fprintf(stderr, "pdsfem serve: internal error %lld: %s\n", static_cast<long long>(id),
                       printable(e.what(), 500).c_str());
          if (!c.wrote()) c.answer_and_close(500, "internal", "internal error (the daemon's log has the details)");
          break;
        } catch (...) {
          std::fprintf(stderr, "pdsfem serve: internal error %lld: unknown exception\n",
                       static_cast<long long>(next_incident++));
          if (!c.wrote()) c.answer_and_close(500, "internal", "internal error (the daemon's log has the details)");
          break;
        }
        if (!c.flush() || !ok || closed) break;
      }
    }
  } catch (...) {
    std::fprintf(stderr, "pdsfem serve: internal error %lld: unknown failure on a connection\n",
                 static_cast<long long>(next_incident++));
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return true;
}

}  // namespace pdsfem::service
