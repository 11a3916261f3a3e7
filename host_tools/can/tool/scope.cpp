#include "host_tools/can/tool/scope.hpp"

#include <fmt/format.h>
#include <httplib.h>

#include <nlohmann/json.hpp>

#include <charconv>
#include <chrono>
#include <csignal>
#include <deque>
#include <fstream>
#include <future>
#include <iterator>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <sys/socket.h>

#include "host_tools/can/tool/duration.hpp"
#include "host_tools/can/tool/frame_text.hpp"
#include "host_tools/can/tool/scope_assets.hpp"
#include "host_tools/can/tool/scope_history.hpp"

namespace comanip::can_tool {

namespace {

using nlohmann::json;

int report(const Status& s, CommandIo io) {
  if (!s.ok()) io.err << "comanip-can: " << s.message << "\n";
  return to_int(s.code);
}

// One press of a button in the page, run on the board client's thread.
struct Job {
  std::string action;  // arm, disarm, clear, beta, ramp
  std::string value;   // beta, ramp: the target as typed
  std::string over;    // ramp: the duration as typed ("2s")
  std::promise<json> done;
};

// What the HTTP threads see. The board client is never touched from them.
struct Shared {
  explicit Shared(std::size_t capacity) : history(capacity) {}
  std::mutex m;
  ScopeHistory history;
  json state = json::object();
  std::deque<std::shared_ptr<Job>> jobs;
  bool closing = false;
};

// A reply to the page may wait this long for its command: a command's own timeouts (the reply
// timeout and its retries, a staged set's commit) are far shorter; this only bounds a stuck tool.
constexpr auto kJobWait = std::chrono::seconds(30);
// The board client's loop: a slice of background duties (heartbeats in and out, telemetry), then
// the queued commands. 20 ms: a button press reaches the bus within a tenth of a human reaction.
constexpr double kSlice_s = 0.02;

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The page's controls through the CLI's own functions, on the client the scope holds: the same
// checks, the same messages, the same exit codes as `comanip-can arm`, `set beta V`, ...
json run_job(BoardClient& client, const Job& job) {
  std::ostringstream out, err;
  const CommandIo io{out, err};
  const Connect same = [&client](BoardClient*& c) {
    c = &client;
    return Status::success();
  };
  int rc = to_int(ExitCode::kUsage);
  if (job.action == "arm") rc = run_command(same, can::CommandCode::kArm, io);
  if (job.action == "disarm") rc = run_command(same, can::CommandCode::kDisarm, io);
  if (job.action == "clear") rc = run_command(same, can::CommandCode::kClearFault, io);
  if (job.action == "beta") rc = run_set(same, {"beta", job.value}, io);
  if (job.action == "ramp") rc = run_ramp(same, "beta", job.value, job.over, io);
  std::string command = job.action == "beta"   ? "set beta " + job.value
                        : job.action == "ramp" ? "ramp beta " + job.value + " --over " + job.over
                                               : job.action;
  return json{{"command", command}, {"exit", rc}, {"ok", rc == 0}, {"out", trimmed(out.str())},
              {"err", trimmed(err.str())}};
}

// telemetry_rate for the run, as `monitor` does it (commands.cpp, RateScope): set if asked or if
// telemetry is off, put back at the end.
struct RateChange {
  float previous = 0.0f;
  bool changed = false;
};

Status begin_rate(BoardClient& c, float asked, float& in_force, RateChange& rc) {
  const ParamEntry& p = *find_param("telemetry_rate");
  if (Status s = c.read_param(p, rc.previous); !s.ok()) return s;
  in_force = rc.previous;
  float rate = asked;
  if (rate <= 0.0f && rc.previous <= 0.0f) rate = kScopeRate_Hz;
  if (rate <= 0.0f || rate == rc.previous) return Status::success();
  if (Status s = c.write_param(p, rate, in_force); !s.ok()) return s;
  rc.changed = true;
  return Status::success();
}

}  // namespace

int run_scope(const Connect& connect, const ScopeOptions& o, CommandIo io) {
  std::optional<double> duration;
  if (!o.duration.empty()) {
    const DurationParse d = parse_duration(o.duration);
    if (!d.seconds) return report(Status::fail(ExitCode::kUsage, "--duration: " + d.error), io);
    duration = d.seconds;
  }
  if (o.port < 0 || o.port > 65535) {
    return report(Status::fail(ExitCode::kUsage, fmt::format("--port {}: not a TCP port (0..65535)", o.port)), io);
  }
  if (o.history < 1) return report(Status::fail(ExitCode::kUsage, "--history: at least 1 sample"), io);
  // A browser that goes away mid-reply must not kill the tool (and with it the heartbeat).
  std::signal(SIGPIPE, SIG_IGN);

  // dygraphs from Debian's package, read once: the page says what is missing if it is not there.
  const std::optional<std::string> dygraph_js = read_file(o.dygraphs_dir + "/dygraph.min.js");
  const std::optional<std::string> dygraph_css = read_file(o.dygraphs_dir + "/dygraph.min.css");
  if (!dygraph_js) {
    io.err << fmt::format("comanip-can: scope: {}/dygraph.min.js not found (apt-get install libjs-dygraphs, or "
                          "--dygraphs DIR): the page will show no plots\n",
                          o.dygraphs_dir);
  }

  Shared shared(static_cast<std::size_t>(o.history));
  httplib::Server server;
  // Only this machine, and only pages of this server: the controls arm a robot. A Host header
  // other than our own address is a DNS-rebinding page; a POST without the custom header is a
  // cross-site form (a browser sends that header cross-origin only after a CORS preflight, which
  // this server never grants).
  int port = 0;
  server.set_pre_routing_handler([&port](const httplib::Request& req, httplib::Response& res) {
    const std::string host = req.get_header_value("Host");
    if (host != fmt::format("127.0.0.1:{}", port) && host != fmt::format("localhost:{}", port)) {
      res.status = 403;
      res.set_content("comanip-can scope: Host " + host + " refused (open http://127.0.0.1:PORT/)\n", "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.method == "POST" && req.get_header_value("X-Comanip-Scope") != "1") {
      res.status = 403;
      res.set_content("comanip-can scope: a control without the page's header refused\n", "text/plain");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  server.set_keep_alive_timeout(1);  // an idle browser connection does not hold up the end
  // SO_REUSEADDR (a restart binds again at once) but not httplib's default SO_REUSEPORT, with which a
  // second scope on the same port would bind too and the two would share the browsers' requests.
  server.set_socket_options([](socket_t sock) {
    const int yes = 1;
    (void)setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  for (const ScopeAsset& a : scope_assets()) {
    const std::string type = a.name.ends_with(".html")  ? "text/html; charset=utf-8"
                             : a.name.ends_with(".js")  ? "text/javascript; charset=utf-8"
                                                        : "text/css; charset=utf-8";
    const std::string body(a.data, a.size);
    const std::string path = a.name == "scope.html" ? "/" : "/" + std::string(a.name);
    server.Get(path, [body, type](const httplib::Request&, httplib::Response& res) { res.set_content(body, type); });
  }
  const auto serve_optional = [&server](const std::string& path, const std::optional<std::string>& body,
                                        const std::string& type) {
    server.Get(path, [body, type](const httplib::Request&, httplib::Response& res) {
      if (body) {
        res.set_content(*body, type);
      } else {
        res.status = 404;
        res.set_content("not found: install Debian's libjs-dygraphs\n", "text/plain");
      }
    });
  };
  serve_optional("/dygraphs/dygraph.min.js", dygraph_js, "text/javascript; charset=utf-8");
  serve_optional("/dygraphs/dygraph.min.css", dygraph_css, "text/css; charset=utf-8");

  // The page's one poll: the board's state and the rows it has not seen yet.
  server.Get("/api/poll", [&shared](const httplib::Request& req, httplib::Response& res) {
    std::uint64_t after = 0;
    const std::string text = req.get_param_value("after");
    if (!text.empty() && std::from_chars(text.data(), text.data() + text.size(), after).ec != std::errc()) {
      res.status = 400;
      return;
    }
    std::uint64_t next = 0, skipped = 0;
    std::string rows, state;
    {
      const std::lock_guard<std::mutex> lock(shared.m);
      rows = shared.history.rows_json(after, kScopeRowsPerReply, &next, &skipped);
      state = shared.state.dump();
    }
    res.set_header("Cache-Control", "no-store");
    res.set_content(fmt::format("{{\"state\":{},\"next\":{},\"skipped\":{},\"rows\":{}}}", state, next, skipped, rows),
                    "application/json");
  });
  for (const char* action : {"arm", "disarm", "clear", "beta", "ramp"}) {
    server.Post(fmt::format("/api/{}", action), [&shared, action = std::string(action)](const httplib::Request& req,
                                                                                         httplib::Response& res) {
      auto job = std::make_shared<Job>();
      job->action = action;
      job->value = req.get_param_value("value");
      job->over = req.has_param("over") ? req.get_param_value("over") : "0s";
      std::future<json> done = job->done.get_future();
      {
        const std::lock_guard<std::mutex> lock(shared.m);
        if (shared.closing) {
          res.status = 503;
          res.set_content(json{{"ok", false}, {"exit", -1}, {"err", "the scope is ending"}}.dump(), "application/json");
          return;
        }
        shared.jobs.push_back(job);
      }
      if (done.wait_for(kJobWait) != std::future_status::ready) {
        res.status = 504;
        res.set_content(json{{"ok", false}, {"exit", -1}, {"err", "no answer from the scope's board loop"}}.dump(),
                        "application/json");
        return;
      }
      res.set_content(done.get().dump(), "application/json");
    });
  }

  // The port first: a scope that cannot be served should not touch the bus.
  port = o.port == 0 ? server.bind_to_any_port("127.0.0.1") : (server.bind_to_port("127.0.0.1", o.port) ? o.port : -1);
  if (port <= 0) {
    return report(Status::fail(ExitCode::kIoError, fmt::format("scope: cannot listen on 127.0.0.1:{} (in use? "
                                                               "--port chooses another, 0 any free one)",
                                                               o.port)),
                  io);
  }

  BoardClient* c = nullptr;
  if (Status s = connect(c); !s.ok()) return report(s, io);
  c->set_stop(o.stop);
  RateChange rate_change;
  float rate = 0.0f;
  if (Status s = begin_rate(*c, o.rate_Hz, rate, rate_change); !s.ok()) return report(s, io);
  std::string rate_note;
  if (o.rate_Hz <= 0.0f && rate_change.changed) {
    rate_note = "was off: on for this scope, off again when it ends";
    io.err << fmt::format("comanip-can: {}: telemetry was off; telemetry_rate = {} Hz while this scope runs, 0 again "
                          "when it ends (--rate HZ chooses the rate)\n",
                          c->where(), format_number(rate));
  }

  const double t0 = c->clock().now_s();
  // The rows' time from the first sample's (the transport's receive stamps have their own origin).
  std::optional<double> t0_rows;
  const auto session = std::chrono::duration_cast<std::chrono::milliseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
  std::uint16_t law_status = 0;  // of the latest sample
  TelemetryAssembler assembler(rate, [&shared, &t0_rows, &law_status](const TelemetrySample& s) {
    if (!t0_rows) t0_rows = s.time_s;
    law_status = s.status.law_status;
    const ScopeRow row = scope_row(s, *t0_rows);
    const std::lock_guard<std::mutex> lock(shared.m);
    shared.history.push(row);
  });
  c->set_telemetry_sink([&assembler](const BoardClient::Frame& f) { assembler.on_frame(f.frame, f.time_s); });
  const BoardIdentity& id = *c->identity();
  const std::string firmware = fmt::format("{}.{}.{}, build {:08x}", id.version.major, id.version.minor,
                                           id.version.patch, id.version.build_id);
  const auto snapshot = [&](bool ending) {
    json s{{"session", session},   {"where", c->where()},     {"firmware", firmware},
           {"rate_Hz", rate},      {"rate_note", rate_note},  {"elapsed_s", c->clock().now_s() - t0},
           {"samples", assembler.complete()}, {"lost", assembler.lost()}, {"ending", ending},
           {"present", c->presence().present(c->clock().now_s())}, {"law_status", law_status_names(law_status)}};
    if (const auto& hb = c->presence().last()) {
      s["state"] = can::kBoardStateNames[static_cast<std::size_t>(hb->state)];
      s["faults"] = fault_names(hb->faults);
      s["faults_word"] = hb->faults;
      s["flags"] = flag_names(hb->flags);
      s["uptime_s"] = hb->uptime_10ms / 100.0;
    }
    const std::lock_guard<std::mutex> lock(shared.m);
    shared.state = std::move(s);
  };
  snapshot(false);

  std::thread http([&server] { server.listen_after_bind(); });
  io.out << fmt::format("comanip-can scope: http://127.0.0.1:{}/  ({}, telemetry {} Hz; Ctrl-C or kill ends it)\n",
                        port, c->where(), format_number(rate))
         << std::flush;

  Status run;
  for (;;) {
    const double now = c->clock().now_s();
    if ((o.stop && o.stop()) || (duration && now - t0 >= *duration)) break;
    run = c->pump(kSlice_s);
    if (!run.ok()) break;
    std::deque<std::shared_ptr<Job>> jobs;
    {
      const std::lock_guard<std::mutex> lock(shared.m);
      jobs.swap(shared.jobs);
    }
    for (const auto& job : jobs) {
      json result = run_job(*c, *job);
      io.out << fmt::format("page: {} -> exit {}{}{}\n", result["command"].get<std::string>(),
                            result["exit"].get<int>(), result["err"].get<std::string>().empty() ? "" : ": ",
                            result["err"].get<std::string>())
             << std::flush;
      job->done.set_value(std::move(result));
    }
    snapshot(false);
  }

  // The end: no new commands, the queued ones answered, the rate put back, then the server.
  {
    const std::lock_guard<std::mutex> lock(shared.m);
    shared.closing = true;
    for (const auto& job : shared.jobs) {
      job->done.set_value(json{{"ok", false}, {"exit", -1}, {"err", "the scope is ending"}});
    }
    shared.jobs.clear();
  }
  snapshot(true);
  c->set_telemetry_sink(nullptr);
  c->set_stop(nullptr);
  std::string restore;
  if (rate_change.changed) {
    float in_force = 0.0f;
    const Status s = c->write_param(*find_param("telemetry_rate"), rate_change.previous, in_force);
    if (!s.ok()) restore = "could not put telemetry_rate back: " + s.message;
  }
  server.stop();
  http.join();
  io.out << fmt::format("scope ended: {} samples, {} lost\n", assembler.complete(), assembler.lost());
  if (!restore.empty()) io.err << "comanip-can: " << restore << "\n";
  return report(run, io);
}

}  // namespace comanip::can_tool
