// PolicyEndpoint: the openpi-compatible policy WebSocket (protocol in policy_protocol.h) over an
// ActionSource. Each connection sends the metadata map first, then answers every observation
// message with an action message, or with a text error frame — after which it keeps serving.
// Stateless across requests except for the connection's sequence counter and timing.
#pragma once

#include <memory>

#include "vla/runtime/action_source.h"
#include "vla/serve/metrics.h"
#include "vla/serve/websocket_endpoint.h"

namespace vla::serve {

class PolicyEndpoint : public MessageEndpoint {
 public:
  PolicyEndpoint(std::shared_ptr<runtime::ActionSource> source, Metrics& metrics);
  std::unique_ptr<MessageHandler> open(const Request& upgrade) override;

 private:
  std::shared_ptr<runtime::ActionSource> source_;
  runtime::ActionSourceInfo info_;
  Metrics& metrics_;
};

}  // namespace vla::serve
