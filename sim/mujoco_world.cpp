#include "sim/mujoco_world.hpp"

#include <atomic>
#include <cstring>
#include <mutex>
#include <vector>

#include <mujoco/mujoco.h>

#include "io/input_file.hpp"
#include "polygmap/core/error.hpp"

namespace polygmap::sim {
namespace {

/// MuJoCo messages may span several lines; polygmap's errors are one line.
std::string oneLine(const char* msg) {
  std::string s = msg ? msg : "";
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '\n' || c == '\r') {
      if (!out.empty() && out.back() != ' ') out += "; ";
    } else {
      out += c;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out;
}

std::mutex g_warning_mutex;
std::string g_last_warning;

// MuJoCo calls these through plain C function pointers. Throwing from the error handler unwinds
// through MuJoCo's C frames (x86-64 code carries unwind tables), which is how MuJoCo's own
// documentation suggests C++ programs recover; the alternative, returning, lets MuJoCo continue
// in an undefined state.
void onMujocoError(const char* msg) { throw MujocoError("MuJoCo error: " + oneLine(msg)); }

void onMujocoWarning(const char* msg) {
  std::lock_guard<std::mutex> lock(g_warning_mutex);
  g_last_warning = oneLine(msg);
}

std::atomic<std::uint64_t> g_next_uid{1};

}  // namespace

void installMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = &onMujocoError;
    mju_user_warning = &onMujocoWarning;
  });
}

std::string lastMujocoWarning() {
  std::lock_guard<std::mutex> lock(g_warning_mutex);
  return g_last_warning;
}

void MujocoWorld::ModelDeleter::operator()(mjModel* m) const { mj_deleteModel(m); }
void MujocoWorld::DataDeleter::operator()(mjData* d) const { mj_deleteData(d); }

MujocoWorld::MujocoWorld(mjModel* m) : model_(m), uid_(g_next_uid.fetch_add(1)) {
  mjData* d = nullptr;
  try {
    d = mj_makeData(m);
  } catch (const MujocoError& e) {
    throw InputError(std::string("MJCF: cannot allocate the model's data: ") + e.what());
  }
  if (!d) throw InputError("MJCF: cannot allocate the model's data (mj_makeData failed)");
  data_.reset(d);
  forward();
}

MujocoWorld::MujocoWorld(MujocoWorld&&) noexcept = default;
MujocoWorld& MujocoWorld::operator=(MujocoWorld&&) noexcept = default;
MujocoWorld::~MujocoWorld() = default;

MujocoWorld MujocoWorld::fromXml(const std::string& xml) {
  installMujocoHandlers();
  if (xml.empty()) throw InputError("MJCF: empty document");
  // mjVFS holds 2000 file names of 1000 characters: ~2 MB, so it lives on the heap.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kName = "polygmap_model.xml";
  mjModel* m = nullptr;
  char err[1024] = "";
  try {
    if (mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(xml.size())) != 0)
      throw InputError("MJCF: cannot create the in-memory file");
    const int i = mj_findFileVFS(vfs.get(), kName);
    std::memcpy(vfs->filedata[i], xml.data(), xml.size());
    m = mj_loadXML(kName, vfs.get(), err, sizeof(err));
  } catch (const MujocoError& e) {
    mj_deleteVFS(vfs.get());
    throw InputError(std::string("MJCF: ") + e.what());
  } catch (...) {
    mj_deleteVFS(vfs.get());
    throw;
  }
  mj_deleteVFS(vfs.get());
  if (!m) throw InputError("MJCF: " + (err[0] ? oneLine(err) : std::string("MuJoCo refused the model")));
  return MujocoWorld(m);
}

MujocoWorld MujocoWorld::fromFile(const std::string& path) {
  io::requireRegularFile(path, "MJCF file");  // MuJoCo would block on a FIFO
  installMujocoHandlers();
  char err[1024] = "";
  mjModel* m = nullptr;
  try {
    m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  } catch (const MujocoError& e) {
    throw InputError(path + ": " + e.what());
  }
  if (!m) throw InputError(path + ": " + (err[0] ? oneLine(err) : std::string("MuJoCo refused the model")));
  return MujocoWorld(m);
}

int MujocoWorld::mocapId(const std::string& body) const {
  const int b = mj_name2id(model_.get(), mjOBJ_BODY, body.c_str());
  if (b < 0) throw InputError("MujocoWorld: no body named '" + body + "'");
  const int id = model_->body_mocapid[b];
  if (id < 0) throw InputError("MujocoWorld: body '" + body + "' is not a mocap body");
  return id;
}

void MujocoWorld::setMocapPose(const std::string& body, const Pose& T_world_body) {
  setMocapPose(mocapId(body), T_world_body);
}

void MujocoWorld::setMocapPose(int mocap_id, const Pose& T) {
  if (mocap_id < 0 || mocap_id >= model_->nmocap)
    throw InputError("MujocoWorld: mocap id " + std::to_string(mocap_id) + " out of range [0, " +
                     std::to_string(model_->nmocap) + ")");
  if (!T.isFinite()) throw InputError("MujocoWorld: non-finite mocap pose");
  mjtNum* p = data_->mocap_pos + 3 * mocap_id;
  mjtNum* q = data_->mocap_quat + 4 * mocap_id;  // MuJoCo order: w, x, y, z
  p[0] = T.translation.x();
  p[1] = T.translation.y();
  p[2] = T.translation.z();
  q[0] = T.rotation.w();
  q[1] = T.rotation.x();
  q[2] = T.rotation.y();
  q[3] = T.rotation.z();
}

void MujocoWorld::forward() { mj_forward(model_.get(), data_.get()); }

Pose MujocoWorld::bodyPose(const std::string& body) const {
  const int b = mj_name2id(model_.get(), mjOBJ_BODY, body.c_str());
  if (b < 0) throw InputError("MujocoWorld: no body named '" + body + "'");
  const mjtNum* p = data_->xpos + 3 * b;
  const mjtNum* q = data_->xquat + 4 * b;
  return Pose(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), Eigen::Vector3d(p[0], p[1], p[2]));
}

}  // namespace polygmap::sim
