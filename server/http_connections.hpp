// How gaitoptd holds its HTTP connections, so that idle and slow clients cannot starve it.
//
// cpp-httplib (0.11) serves each connection on one thread of a fixed pool and waits for a
// request's bytes for as long as the client keeps sending something, so a few hundred idle or
// trickling connections hold every thread and the service stops answering. Here:
//  - a connection gets a thread as soon as it is accepted: the pool grows on demand up to the
//    connection cap and shrinks back to its idle size when the burst is over;
//  - beyond `max_connections` open at once, a new connection is answered 503 at once and closed;
//  - a connection without a request in progress is closed after `idle_timeout_seconds`, one
//    whose request (line, headers and body) has not fully arrived `request_timeout_seconds`
//    after its first byte is answered 408 and closed, and a client that does not read its
//    answer for `write_timeout_seconds` is dropped;
//  - a connection serves at most `max_requests_per_connection` requests (keep-alive).
// cpp-httplib's parser, router and handlers stay as they are: only the socket underneath is
// ours (httplib::Stream), the way its own TLS server plugs in.
#pragma once

#include <memory>

#include "server/server_metrics.hpp"

namespace httplib {
class Server;
}

namespace gaitopt::server {

struct ConnectionLimits {
  int idle_threads = 8;        // HTTP threads kept when nothing is open
  int max_connections = 1024;  // open at once; beyond: 503 and close
  double idle_timeout_seconds = 5.0;
  double request_timeout_seconds = 30.0;
  double write_timeout_seconds = 5.0;
  int max_requests_per_connection = 100;
};

// An httplib::Server whose connections are held as above; `metrics` counts them.
std::unique_ptr<httplib::Server> makeGuardedHttpServer(const ConnectionLimits& limits,
                                                       ServerMetrics& metrics);

}  // namespace gaitopt::server
