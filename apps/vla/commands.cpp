#include "commands.h"

namespace vla::app {

void add_all_commands(CLI::App& app) {
  add_info_command(app);
  add_render_command(app);
  add_sim_command(app);
  add_record_command(app);
  add_train_command(app);
  add_eval_command(app);
  add_serve_command(app);
}

}  // namespace vla::app
