#include "vla/serve/policy_endpoint.h"

#include <chrono>

#include "vla/core/error.h"
#include "vla/core/log.h"
#include "vla/serve/policy_protocol.h"

namespace vla::serve {

namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

class PolicyConnection : public MessageHandler {
 public:
  PolicyConnection(std::shared_ptr<runtime::ActionSource> source, runtime::ActionSourceInfo info,
                   Metrics& metrics)
      : source_(std::move(source)), info_(std::move(info)), metrics_(metrics) {}

  std::optional<WsMessage> greeting() override {
    return WsMessage{true, encode_metadata(policy_metadata(info_))};
  }

  WsMessage handle(std::string_view data, bool binary) override {
    const auto start = std::chrono::steady_clock::now();
    ++requests_;
    try {
      if (!binary) {
        throw_invalid_argument("send observations as msgpack in binary frames, not text");
      }
      DecodedPolicyRequest decoded = decode_policy_request(data, info_);
      if (!decoded.has_sequence) decoded.request.sequence = requests_;
      ServerTiming timing;
      timing.decode_ms = ms_since(start);
      timing.prev_total_ms = prev_total_ms_;
      const auto infer_start = std::chrono::steady_clock::now();
      runtime::ActionReply reply = source_->infer(decoded.request);
      reply.sequence = decoded.request.sequence;
      timing.infer_ms = ms_since(infer_start);
      if (const std::string bad = non_finite_action(reply, /*as_float32=*/true); !bad.empty()) {
        prev_total_ms_ = ms_since(start);
        metrics_.increment("vla_policy_ws_messages_total", R"(result="internal_error")");
        log::warn("serve: policy WebSocket: {}", bad);
        return WsMessage{false, error_frame(bad)};
      }
      WsMessage out{true, encode_policy_reply(reply, timing)};
      prev_total_ms_ = ms_since(start);
      metrics_.increment("vla_policy_ws_messages_total", R"(result="ok")");
      metrics_.observe("vla_policy_ws_seconds", "", prev_total_ms_ / 1e3);
      return out;
    } catch (const Error& e) {
      prev_total_ms_ = ms_since(start);
      const bool internal =
          e.category() == ErrorCategory::kInternal || e.category() == ErrorCategory::kIo;
      metrics_.increment("vla_policy_ws_messages_total",
                         internal ? R"(result="internal_error")" : R"(result="bad_request")");
      if (internal) {
        log::warn("serve: policy WebSocket request failed: {}", e.what());
        return WsMessage{false, error_frame("internal error while running the policy")};
      }
      return WsMessage{false, error_frame(e.what())};
    } catch (const std::exception& e) {
      prev_total_ms_ = ms_since(start);
      metrics_.increment("vla_policy_ws_messages_total", R"(result="internal_error")");
      log::warn("serve: policy WebSocket request failed: {}", e.what());
      return WsMessage{false, error_frame("internal error while running the policy")};
    }
  }

 private:
  std::shared_ptr<runtime::ActionSource> source_;
  runtime::ActionSourceInfo info_;
  Metrics& metrics_;
  std::uint64_t requests_ = 0;
  double prev_total_ms_ = -1.0;
};

}  // namespace

PolicyEndpoint::PolicyEndpoint(std::shared_ptr<runtime::ActionSource> source, Metrics& metrics)
    : source_(std::move(source)), info_(source_->info()), metrics_(metrics) {}

std::unique_ptr<MessageHandler> PolicyEndpoint::open(const Request&) {
  metrics_.increment("vla_policy_ws_connections_total");
  return std::make_unique<PolicyConnection>(source_, info_, metrics_);
}

}  // namespace vla::serve
