#include "test_client.h"

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <stdexcept>

namespace vla::serve::testing {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

HttpResult to_result(const http::response<http::string_body>& res) {
  HttpResult out;
  out.status = static_cast<int>(res.result_int());
  out.body = res.body();
  for (const auto& f : res) {
    out.headers[lower(std::string(f.name_string()))] = std::string(f.value());
  }
  return out;
}

tcp::endpoint loopback(int port) {
  return tcp::endpoint(net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port));
}

}  // namespace

HttpResult http_request(int port, const std::string& method, const std::string& target,
                        const std::string& body,
                        const std::map<std::string, std::string>& headers) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(30));
  stream.connect(loopback(port));
  http::request<http::string_body> req(http::string_to_verb(method), target, 11);
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  for (const auto& [k, v] : headers) req.set(k, v);
  if (!body.empty() || method == "POST") {
    if (!headers.count("Content-Type")) req.set(http::field::content_type, "application/json");
    req.body() = body;
  }
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64u << 20);
  http::read(stream, buffer, parser);
  beast::error_code ec;
  stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  return to_result(parser.get());
}

HttpResult raw_exchange(int port, const std::string& raw) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(30));
  stream.connect(loopback(port));
  net::write(stream, net::buffer(raw));
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(stream, buffer, res);
  return to_result(res);
}

struct WsClient::Impl {
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws{ioc};
  beast::flat_buffer buffer;
};

WsClient::WsClient(int port, const std::string& target,
                   const std::map<std::string, std::string>& headers)
    : impl_(std::make_unique<Impl>()) {
  beast::get_lowest_layer(impl_->ws).expires_after(std::chrono::seconds(30));
  beast::get_lowest_layer(impl_->ws).connect(loopback(port));
  beast::get_lowest_layer(impl_->ws).expires_never();
  impl_->ws.set_option(websocket::stream_base::decorator([headers](websocket::request_type& req) {
    for (const auto& [k, v] : headers) req.set(k, v);
  }));
  impl_->ws.read_message_max(64u << 20);
  websocket::response_type res;
  beast::error_code ec;
  impl_->ws.handshake(res, "127.0.0.1:" + std::to_string(port), target, ec);
  if (ec) {
    throw std::runtime_error("WebSocket upgrade refused: HTTP " + std::to_string(res.result_int()) +
                             " " + ec.message());
  }
}

WsClient::~WsClient() = default;

void WsClient::send_binary(const std::string& data) {
  impl_->ws.binary(true);
  impl_->ws.write(net::buffer(data));
}

void WsClient::send_text(const std::string& data) {
  impl_->ws.text(true);
  impl_->ws.write(net::buffer(data));
}

WsFrame WsClient::read() {
  impl_->buffer.clear();
  beast::error_code ec;
  impl_->ws.read(impl_->buffer, ec);
  if (ec) throw std::runtime_error("WebSocket read failed: " + ec.message());
  return WsFrame{impl_->ws.got_binary(), beast::buffers_to_string(impl_->buffer.data())};
}

int WsClient::close_code() const {
  return static_cast<int>(impl_->ws.reason().code);
}

void WsClient::close() {
  beast::error_code ec;
  impl_->ws.close(websocket::close_code::normal, ec);
}

int websocket_upgrade_status(int port, const std::string& target,
                             const std::map<std::string, std::string>& headers) {
  // A hand-made upgrade request: Beast's client handshake hides the status of a refusal.
  std::map<std::string, std::string> upgrade = headers;
  upgrade["Connection"] = "Upgrade";
  upgrade["Upgrade"] = "websocket";
  upgrade["Sec-WebSocket-Version"] = "13";
  upgrade["Sec-WebSocket-Key"] = "dGhlIHNhbXBsZSBub25jZQ==";
  return http_request(port, "GET", target, "", upgrade).status;
}

}  // namespace vla::serve::testing
