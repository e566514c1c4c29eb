// Model: a compiled MuJoCo model (mjModel) loaded from an MJCF string the project writes.
//
// As in MuJoCo itself, the compiled model is constant and shared; all per-episode state lives in
// an mjData made from it (see Data below), so many environments can share one Model.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <string_view>

namespace vla::sim {

class Model {
 public:
  // Compiles MJCF text. `source_name` names the model in error messages. Throws vla::Error
  // (bad file) with MuJoCo's compiler message when the XML does not compile.
  // The result converts to shared_ptr<const Model> for sharing.
  static std::shared_ptr<Model> from_xml(const std::string& xml,
                                         const std::string& source_name = "<mjcf>");
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  const mjModel* get() const { return model_; }
  // For a model one owner varies between episodes (colours, lights). Never mutate a Model that
  // others share: mjData made from it would see the change mid-episode.
  mjModel* mutable_get() { return model_; }

  // Object ids by name; throw vla::Error (invalid argument) naming the known objects.
  int camera_id(std::string_view name) const;
  int body_id(std::string_view name) const;
  int geom_id(std::string_view name) const;
  int actuator_id(std::string_view name) const;
  // -1 when absent (for optional objects such as distractors).
  int find_geom(std::string_view name) const;
  int find_body(std::string_view name) const;

 private:
  explicit Model(mjModel* model) : model_(model) {}
  int id_or_throw(int type, std::string_view name, const char* what) const;
  mjModel* model_;
};

// Data: the mutable simulation state of one episode for one Model.
class Data {
 public:
  explicit Data(std::shared_ptr<const Model> model);
  ~Data();
  Data(const Data&) = delete;
  Data& operator=(const Data&) = delete;

  mjData* get() { return data_; }
  const mjData* get() const { return data_; }
  const mjModel* model() const { return model_->get(); }

 private:
  std::shared_ptr<const Model> model_;
  mjData* data_;
};

}  // namespace vla::sim
