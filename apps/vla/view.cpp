// `vla view DATASET_DIR`: the dataset viewer — episodes with their cameras, depth, state and
// action plots, sound and annotations; frame sets and QA sets with their labels (docs/view.md).
// Thin: parse flags, start serve::ViewServer, wait for a signal (page_command.h).
#include <memory>
#include <string>

#include "commands.h"
#include "page_command.h"
#include "vla/serve/view_api.h"

namespace vla::app {

void add_view_command(CLI::App& app) {
  auto o = std::make_shared<PageOptions>();
  CLI::App* cmd = add_page_subcommand(
      app, "view", "Dataset viewer: episodes (cameras, depth, plots, sound), frame sets, QA sets",
      "DATASET_DIR", "a folder with episodes.hdf5, labels.csv + images/ or qa.csv + images/", *o);
  cmd->callback([o] {
    // ViewServer refuses a folder that holds no dataset.
    serve_page_until_signal<serve::ViewServer>("view", *o, [&](const serve::ViewServer& server) {
      std::string kinds;
      for (const auto& k : server.api().kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
      return o->dir + " (" + kinds + ")";
    });
  });
}

}  // namespace vla::app
