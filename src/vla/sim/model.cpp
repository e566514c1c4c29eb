#include "vla/sim/model.h"

#include <array>
#include <string>

#include "vla/core/error.h"

namespace vla::sim {
namespace {

// mjVFS holds fixed-size name tables (about 2 MB), so it lives on the heap.
struct VfsDeleter {
  void operator()(mjVFS* vfs) const {
    mj_deleteVFS(vfs);
    delete vfs;
  }
};

std::string known_names(const mjModel* m, int type) {
  int count = 0;
  switch (type) {
    case mjOBJ_CAMERA:
      count = m->ncam;
      break;
    case mjOBJ_BODY:
      count = m->nbody;
      break;
    case mjOBJ_GEOM:
      count = m->ngeom;
      break;
    case mjOBJ_ACTUATOR:
      count = m->nu;
      break;
    default:
      break;
  }
  std::string out;
  for (int i = 0; i < count; ++i) {
    const char* name = mj_id2name(m, type, i);
    if (name == nullptr || *name == '\0') continue;
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out.empty() ? "(none)" : out;
}

}  // namespace

std::shared_ptr<Model> Model::from_xml(const std::string& xml, const std::string& source_name) {
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  const char* file_name = "model.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file_name, static_cast<int>(xml.size())) != 0) {
    throw_invalid_argument("MJCF " + source_name + ": could not allocate the in-memory file");
  }
  const int index = mj_findFileVFS(vfs.get(), file_name);
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[index]));

  std::array<char, 1024> error{};
  mjModel* model = mj_loadXML(file_name, vfs.get(), error.data(), static_cast<int>(error.size()));
  if (model == nullptr) {
    throw_bad_file("MJCF " + source_name + " does not compile: " + std::string(error.data()));
  }
  return std::shared_ptr<Model>(new Model(model));
}

Model::~Model() {
  mj_deleteModel(model_);
}

int Model::id_or_throw(int type, std::string_view name, const char* what) const {
  const int id = mj_name2id(model_, type, std::string(name).c_str());
  if (id < 0) {
    throw_invalid_argument("no " + std::string(what) + " named '" + std::string(name) +
                           "' in the model; known: " + known_names(model_, type));
  }
  return id;
}

int Model::camera_id(std::string_view name) const {
  return id_or_throw(mjOBJ_CAMERA, name, "camera");
}
int Model::body_id(std::string_view name) const {
  return id_or_throw(mjOBJ_BODY, name, "body");
}
int Model::geom_id(std::string_view name) const {
  return id_or_throw(mjOBJ_GEOM, name, "geom");
}
int Model::actuator_id(std::string_view name) const {
  return id_or_throw(mjOBJ_ACTUATOR, name, "actuator");
}
int Model::find_geom(std::string_view name) const {
  return mj_name2id(model_, mjOBJ_GEOM, std::string(name).c_str());
}
int Model::find_body(std::string_view name) const {
  return mj_name2id(model_, mjOBJ_BODY, std::string(name).c_str());
}

Data::Data(std::shared_ptr<const Model> model) : model_(std::move(model)) {
  data_ = mj_makeData(model_->get());
  if (data_ == nullptr) throw Error(ErrorCategory::kInternal, "mj_makeData failed (out of memory)");
}

Data::~Data() {
  mj_deleteData(data_);
}

}  // namespace vla::sim
