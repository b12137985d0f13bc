#include "server/http_connections.hpp"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <list>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/http_response.hpp"

// Last: it includes <resolv.h>, whose _res macro breaks Eigen headers included after it.
#include <httplib.h>

namespace gaitopt::server {
namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point after(double seconds) {
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// Waits are cut into slices so that a stopping server (its listening socket closed) releases
// the threads waiting for slow clients at once.
constexpr int kWaitSliceMs = 100;

void addressOf(socket_t fd, bool peer, std::string& ip, int& port) {
  sockaddr_storage address{};
  socklen_t length = sizeof(address);
  auto* sa = reinterpret_cast<sockaddr*>(&address);
  const int rc = peer ? ::getpeername(fd, sa, &length) : ::getsockname(fd, sa, &length);
  char host[NI_MAXHOST] = "";
  char service[NI_MAXSERV] = "";
  if (rc != 0 || ::getnameinfo(sa, length, host, sizeof(host), service, sizeof(service),
                               NI_NUMERICHOST | NI_NUMERICSERV) != 0)
    return;
  ip = host;
  port = std::atoi(service);
}

// A connection's socket under deadlines: reads fail once the current request's deadline has
// passed (or the server stops), writes once the client has not taken its answer for the write
// timeout. Reads are buffered, since httplib reads the request line and headers a byte at a
// time.
class DeadlineStream final : public httplib::Stream {
 public:
  DeadlineStream(socket_t fd, const std::atomic<socket_t>& listener, double write_timeout)
      : fd_(fd), listener_(listener), write_timeout_(write_timeout) {}

  // Waits up to `idle_timeout` for a request's first byte; false when none came, the client
  // closed, or the server stops.
  bool awaitRequest(double idle_timeout) {
    if (begin_ < end_) return true;
    return waitFor(POLLIN, after(idle_timeout), /*stop_with_server=*/true) && fill() > 0;
  }

  // The request now starting must have fully arrived by `timeout` from now.
  void beginRequest(double timeout) {
    deadline_ = after(timeout);
    timed_out_ = false;
  }
  bool timedOut() const { return timed_out_; }

  // The canned answers of the connection layer itself, past the request's own writes.
  void sendRaw(const std::string& bytes) { writeAll(bytes.data(), bytes.size()); }

  bool is_readable() const override { return begin_ < end_ || awaitBytes(); }
  bool is_writable() const override {
    return !timed_out_ && waitFor(POLLOUT, after(write_timeout_), /*stop_with_server=*/false);
  }

  ssize_t read(char* ptr, size_t size) override {
    if (begin_ == end_) {
      if (!awaitBytes()) return -1;
      const ssize_t n = fill();
      if (n <= 0) return n;
    }
    const size_t n = std::min(size, end_ - begin_);
    std::memcpy(ptr, buffer_ + begin_, n);
    begin_ += n;
    return static_cast<ssize_t>(n);
  }

  // After a timeout httplib's own answer (a 400) is dropped: the connection layer answers 408.
  ssize_t write(const char* ptr, size_t size) override {
    if (timed_out_) return -1;
    return writeAll(ptr, size);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    addressOf(fd_, true, ip, port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    addressOf(fd_, false, ip, port);
  }
  socket_t socket() const override { return fd_; }

 private:
  // Waits for the request's next bytes until its deadline; notes a deadline that passed.
  bool awaitBytes() const {
    if (waitFor(POLLIN, deadline_, /*stop_with_server=*/true)) return true;
    timed_out_ = Clock::now() >= deadline_;
    return false;
  }

  bool waitFor(short events, Clock::time_point until, bool stop_with_server) const {
    for (;;) {
      if (stop_with_server && listener_.load() == INVALID_SOCKET) return false;
      const auto left_us =
          std::chrono::duration_cast<std::chrono::microseconds>(until - Clock::now()).count();
      if (left_us <= 0) return false;
      const long long left = (left_us + 999) / 1000;  // rounded up: no wait ends early
      pollfd p{fd_, events, 0};
      const int rc = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, kWaitSliceMs)));
      if (rc > 0) return true;  // ready, or hung up / in error: the next call reports which
      if (rc < 0 && errno != EINTR) return false;
    }
  }

  ssize_t fill() {
    for (;;) {
      const ssize_t n = ::recv(fd_, buffer_, sizeof(buffer_), MSG_DONTWAIT);
      if (n >= 0) {
        begin_ = 0;
        end_ = static_cast<size_t>(n);
        return n;
      }
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
      if (!awaitBytes()) return -1;
    }
  }

  ssize_t writeAll(const char* ptr, size_t size) {
    const Clock::time_point until = after(write_timeout_);
    size_t sent = 0;
    while (sent < size) {
      const ssize_t n = ::send(fd_, ptr + sent, size - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n > 0) {
        sent += static_cast<size_t>(n);
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        if (!waitFor(POLLOUT, until, /*stop_with_server=*/false)) return -1;
      } else {
        return -1;
      }
    }
    return static_cast<ssize_t>(size);
  }

  const socket_t fd_;
  const std::atomic<socket_t>& listener_;
  const double write_timeout_;
  Clock::time_point deadline_ = Clock::now();
  mutable bool timed_out_ = false;
  char buffer_[4096];
  size_t begin_ = 0;
  size_t end_ = 0;
};

// After an answer the client did not wait for (503, 408), the request it is still sending
// is read and dropped for a moment before closing: closing with unread bytes resets the
// connection, and a reset can discard the answer before the client reads it.
void lingeringClose(socket_t fd) {
  ::shutdown(fd, SHUT_WR);
  const Clock::time_point until = after(0.5);
  char sink[4096];
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    pollfd p{fd, POLLIN, 0};
    if (left <= 0 || ::poll(&p, 1, static_cast<int>(left)) <= 0) break;
    if (::recv(fd, sink, sizeof(sink), MSG_DONTWAIT) <= 0) break;
  }
  ::close(fd);
}

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", s);
  return text;
}

std::string cannedError(int status, const char* reason, const std::string& code,
                        const std::string& message, const char* extra_headers) {
  const std::string body =
      renderJson({{"error", {{"code", code}, {"message", message}, {"field", ""}}}});
  return "HTTP/1.1 " + std::to_string(status) + " " + reason +
         "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\nConnection: close\r\n" + extra_headers + "\r\n" + body;
}

// httplib's task queue, grown on demand: a task never waits for a thread while fewer than
// `max_threads` exist. A thread that finds nothing to do while `idle_threads` others wait
// ends; it is joined on the next enqueue, on_idle (the accept loop calls it when no
// connection arrives for a second) or shutdown.
class ElasticThreadPool final : public httplib::TaskQueue {
 public:
  ElasticThreadPool(int idle_threads, int max_threads, ServerMetrics& metrics);
  ~ElasticThreadPool() override;

  void enqueue(std::function<void()> task) override;
  void shutdown() override;
  void on_idle() override;

 private:
  void work(std::list<std::thread>::iterator self);
  void spawnLocked();
  void joinFinished();

  const int idle_threads_;
  const int max_threads_;
  ServerMetrics& metrics_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::list<std::function<void()>> tasks_;
  std::list<std::thread> threads_;
  std::vector<std::thread> finished_;  // ended above the idle size, not joined yet
  int waiting_ = 0;                    // threads waiting for a task
  bool shutdown_ = false;
};

// httplib's server with its sockets held by DeadlineStream (its TLS server plugs in the same
// way: process_and_close_socket is the one hook).
class GuardedHttpServer final : public httplib::Server {
 public:
  GuardedHttpServer(ConnectionLimits limits, ServerMetrics& metrics);

 private:
  bool process_and_close_socket(socket_t sock) override;

  const ConnectionLimits limits_;
  ServerMetrics& metrics_;
  std::atomic<int> open_{0};
};

}  // namespace

ElasticThreadPool::ElasticThreadPool(int idle_threads, int max_threads, ServerMetrics& metrics)
    : idle_threads_(std::max(1, idle_threads)),
      max_threads_(std::max(idle_threads_, max_threads)),
      metrics_(metrics) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (int i = 0; i < idle_threads_; ++i) spawnLocked();
}

ElasticThreadPool::~ElasticThreadPool() { shutdown(); }

void ElasticThreadPool::spawnLocked() {
  threads_.emplace_back();
  const auto self = std::prev(threads_.end());
  *self = std::thread([this, self] { work(self); });
  metrics_.httpThreadsChanged(+1);
}

void ElasticThreadPool::enqueue(std::function<void()> task) {
  joinFinished();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tasks_.push_back(std::move(task));
    if (waiting_ < static_cast<int>(tasks_.size()) &&
        static_cast<int>(threads_.size()) < max_threads_)
      spawnLocked();
  }
  wake_.notify_one();
}

void ElasticThreadPool::on_idle() { joinFinished(); }

void ElasticThreadPool::joinFinished() {
  std::vector<std::thread> done;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done.swap(finished_);
  }
  for (std::thread& t : done) t.join();
}

void ElasticThreadPool::shutdown() {
  std::list<std::thread> threads;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (shutdown_ && threads_.empty()) return;
    shutdown_ = true;
  }
  wake_.notify_all();
  // Threads leave threads_ only while shutdown_ is false, so the list is stable from here.
  for (std::thread& t : threads_) t.join();
  metrics_.httpThreadsChanged(-static_cast<int>(threads_.size()));
  threads_.clear();
  joinFinished();
}

void ElasticThreadPool::work(std::list<std::thread>::iterator self) {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    if (tasks_.empty() && !shutdown_) {
      // Nothing to do and enough threads waiting already: the burst that started it is over.
      if (waiting_ >= idle_threads_) {
        // Hands its own handle to the next joinFinished(); it touches nothing after this.
        finished_.push_back(std::move(*self));
        threads_.erase(self);
        metrics_.httpThreadsChanged(-1);
        return;
      }
      ++waiting_;
      wake_.wait(lock, [this] { return shutdown_ || !tasks_.empty(); });
      --waiting_;
    }
    if (tasks_.empty()) return;  // shut down
    std::function<void()> task = std::move(tasks_.front());
    tasks_.pop_front();
    lock.unlock();
    task();
    lock.lock();
  }
}

GuardedHttpServer::GuardedHttpServer(ConnectionLimits limits, ServerMetrics& metrics)
    : limits_(limits), metrics_(metrics) {
  // Threads for every connection the cap admits, and some to refuse the ones beyond it.
  const int idle = limits_.idle_threads;
  const int most = limits_.max_connections + std::max(16, limits_.idle_threads);
  new_task_queue = [idle, most, &metrics] { return new ElasticThreadPool(idle, most, metrics); };
  // The accept loop calls on_idle (which joins ended threads) after a quiet second.
  set_idle_interval(1, 0);
  set_keep_alive_max_count(static_cast<size_t>(limits_.max_requests_per_connection));
}

bool GuardedHttpServer::process_and_close_socket(socket_t sock) {
  DeadlineStream stream(sock, svr_sock_, limits_.write_timeout_seconds);
  bool served = false;
  const bool refused = open_.fetch_add(1) >= limits_.max_connections;
  if (refused) {
    metrics_.countConnectionRefused();
    stream.sendRaw(cannedError(503, "Service Unavailable", "too_many_connections",
                               "the server has " + std::to_string(limits_.max_connections) +
                                   " connections open; try again shortly",
                               "Retry-After: 1\r\n"));
  } else {
    metrics_.connectionOpened();
    for (int n = 1; n <= limits_.max_requests_per_connection; ++n) {
      if (!stream.awaitRequest(limits_.idle_timeout_seconds)) break;
      stream.beginRequest(limits_.request_timeout_seconds);
      bool closed = false;
      served = process_request(stream, n == limits_.max_requests_per_connection, closed, nullptr);
      if (stream.timedOut()) {
        metrics_.countRequestTimeout();
        stream.sendRaw(cannedError(
            408, "Request Timeout", "request_timeout",
            "the request did not arrive within " + seconds(limits_.request_timeout_seconds) + " s",
            ""));
        break;
      }
      if (!served || closed) break;
    }
    metrics_.connectionClosed();
  }
  open_.fetch_sub(1);
  if (refused || stream.timedOut()) {
    lingeringClose(sock);
  } else {
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
  }
  return served;
}

std::unique_ptr<httplib::Server> makeGuardedHttpServer(const ConnectionLimits& limits,
                                                       ServerMetrics& metrics) {
  return std::make_unique<GuardedHttpServer>(limits, metrics);
}

}  // namespace gaitopt::server
