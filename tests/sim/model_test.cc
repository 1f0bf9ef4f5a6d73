// models/NAME/ (NAME.xml, robot.yaml, scene.xml) against the URDF they were generated from
// (models/NAME/urdf/NAME.urdf by models/gen_robot.py), for each robot: Aliengo and Go2.
//
// The URDF is loaded by MuJoCo itself with fusestatic off (its <visual> elements stripped in
// memory: MuJoCo 2.2.2 refuses Go2's repeated <material>), so every URDF link is its own body;
// this test then lumps the links hanging by fixed joints (rotors, feet, imu, head, ...) into the
// body that owns them, independently of the generator, and compares mass, CoM and full inertia
// tensor of each of our bodies, joint axes, offsets, limits, motors and collision geometry.
// robot.yaml is read with yaml-cpp and checked against the MJCF, against the figures stated for
// the URDF (typed in below, as models/README.md states them), and its take-off and crouch CoM
// and inertia against MuJoCo's; the project's leg kinematics built from it against MuJoCo's
// forward kinematics of the URDF.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bbq/model/leg_kinematics.h"
#include "bbq/model/params.h"
#include "bbq/sim/mujoco_handles.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

// What the URDF says, typed in from its README (a check of the generator's reading of it).
struct RobotCase {
  std::string name;
  int urdf_links;  // links of the URDF: bodies of MuJoCo's import besides the world
  double mass;     // kg, sum of the URDF's link masses
  double hip_x, hip_y, thigh_offset_y, link_length, foot_radius;      // m
  std::array<double, 3> trunk_box;                                    // m, length width height
  double hip_thigh_torque, calf_torque, hip_thigh_speed, calf_speed;  // N m, rad/s
  std::array<double, 2> hip_range, thigh_front_range, thigh_rear_range, calf_range;  // rad
  bool thigh_limited;  // false: `continuous` in the URDF
};

void PrintTo(const RobotCase& c, std::ostream* os) {
  *os << c.name;
}

// Aliengo: models/README.md (the URDF's figures).
const RobotCase kAliengo{
    .name = "aliengo",
    .urdf_links = 31,  // base, trunk, imu_link; per leg 3 links + 3 rotors + foot
    .mass = 24.937,
    .hip_x = 0.2407,
    .hip_y = 0.051,
    .thigh_offset_y = 0.0868,
    .link_length = 0.25,
    .foot_radius = 0.0265,
    .trunk_box = {0.647, 0.15, 0.112},
    .hip_thigh_torque = 35.278,
    .calf_torque = 44.4,
    .hip_thigh_speed = 20.0,
    .calf_speed = 15.89,
    .hip_range = {-1.2217304763960306, 1.2217304763960306},
    .thigh_front_range = {-6.2832, 6.2832},
    .thigh_rear_range = {-6.2832, 6.2832},
    .calf_range = {-2.775073510670984, -0.6457718232379019},
    .thigh_limited = false};
// Go2: the figures stated with the URDF's copy (models/README.md, from the README that came
// with it: 16.087 kg, limits, links 0.213 m, foot r 0.022 m, hips, trunk box).
const RobotCase kGo2{
    .name = "go2",
    .urdf_links = 42,  // base, Head_upper/lower, imu, radar, front_camera; per leg 9
    .mass = 16.087,
    .hip_x = 0.1934,
    .hip_y = 0.0465,
    .thigh_offset_y = 0.0955,
    .link_length = 0.213,
    .foot_radius = 0.022,
    .trunk_box = {0.3762, 0.0935, 0.114},
    .hip_thigh_torque = 23.7,
    .calf_torque = 45.43,
    .hip_thigh_speed = 30.1,
    .calf_speed = 15.70,
    .hip_range = {-1.0472, 1.0472},
    .thigh_front_range = {-1.5708, 3.4907},
    .thigh_rear_range = {-0.5236, 4.5379},
    .calf_range = {-2.7227, -0.83776},
    .thigh_limited = true};

// The generated files hold 12 significant digits: a URDF figure of more (Aliengo's limits,
// -1.2217304763960306 rad) comes back within this.
constexpr double kDigits = 1e-10;

const char* const kLegs[] = {"FR", "FL", "RR", "RL"};
const char* const kJoints[] = {"hip", "thigh", "calf"};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string ModelPath(const std::string& robot, const std::string& file) {
  return ResolveSourcePath("models/" + robot + "/" + file);
}

struct Lumped {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // in the owner body's frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about com, owner frame axes
};

Eigen::Matrix3d Mat(const double* x) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(x);
}

int Id(const mjModel* m, mjtObj type, const std::string& name) {
  return mj_name2id(m, type, name.c_str());
}

// The body of the trunk frame: the one the hips hang from (URDF `trunk` or `base`; ours `trunk`).
int TrunkBody(const mjModel* m) {
  return m->body_parentid[Id(m, mjOBJ_BODY, "FR_hip")];
}

// A world point (a body or geom position of `d`) in the trunk body's frame.
Eigen::Vector3d InTrunk(const mjModel* m, const mjData* d, const double* x_W) {
  const int t = TrunkBody(m);
  return Mat(d->xmat + 9 * t).transpose() *
         (Eigen::Vector3d(x_W) - Eigen::Vector3d(d->xpos + 3 * t));
}

// Lumps the bodies of `m` into their owners (first ancestor with a joint; the root chain is
// named "trunk" and uses the trunk body's frame), evaluated at qpos0.
std::map<std::string, Lumped> LumpBodies(const mjModel* m) {
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  auto owner = [&](int b) {
    while (m->body_jntnum[b] == 0 && m->body_parentid[b] != 0) b = m->body_parentid[b];
    return b;
  };
  auto owner_name = [&](int b) {
    const int o = owner(b);
    if (m->body_jntnum[o] == 0 || m->jnt_type[m->body_jntadr[o]] == mjJNT_FREE)
      return std::string("trunk");
    return std::string(mj_id2name(m, mjOBJ_BODY, o));
  };
  std::map<std::string, int> frame;  // the body that carries the joint, or the trunk body
  for (int b = 1; b < m->nbody; ++b) {
    const std::string o = owner_name(b);
    if (o == "trunk" ? b == TrunkBody(m) : o == mj_id2name(m, mjOBJ_BODY, b)) frame[o] = b;
  }
  std::map<std::string, std::vector<int>> members;
  for (int b = 1; b < m->nbody; ++b) members[owner_name(b)].push_back(b);
  std::map<std::string, Lumped> out;
  for (auto& [o, bodies] : members) {
    const int f = frame.at(o);
    const Eigen::Vector3d p_f(d->xpos + 3 * f);
    const Eigen::Matrix3d R_f = Mat(d->xmat + 9 * f);
    Lumped L;
    for (int b : bodies) L.mass += m->body_mass[b];
    for (int b : bodies)
      L.com +=
          m->body_mass[b] / L.mass * (R_f.transpose() * (Eigen::Vector3d(d->xipos + 3 * b) - p_f));
    for (int b : bodies) {
      const Eigen::Matrix3d R = R_f.transpose() * Mat(d->ximat + 9 * b);
      const Eigen::Matrix3d I_b =
          R * Eigen::Vector3d(m->body_inertia + 3 * b).asDiagonal() * R.transpose();
      const Eigen::Vector3d c = R_f.transpose() * (Eigen::Vector3d(d->xipos + 3 * b) - p_f) - L.com;
      L.inertia += I_b + m->body_mass[b] *
                             (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    }
    out[o] = L;
  }
  mj_deleteData(d);
  return out;
}

// The URDF text without its <visual> elements, with a <mujoco> block that keeps every link a
// body (fusestatic off).
std::string UnfusedUrdf(const std::string& robot) {
  std::string urdf = ReadFile(ModelPath(robot, "urdf/" + robot + ".urdf"));
  // <visual> or <visual ...> (not Gazebo's <visualize>), to its </visual>; never nested.
  auto next_visual = [&](size_t from) {
    for (size_t at = urdf.find("<visual", from); at != std::string::npos;
         at = urdf.find("<visual", at + 1)) {
      const char c = urdf[at + 7];
      if (c == '>' || c == ' ' || c == '\n' || c == '\t') return at;
    }
    return std::string::npos;
  };
  const std::string close = "</visual>";
  for (size_t at = next_visual(0); at != std::string::npos; at = next_visual(at)) {
    const size_t end = urdf.find(close, at);
    EXPECT_NE(end, std::string::npos);
    if (end == std::string::npos) break;
    urdf.erase(at, end + close.size() - at);
  }
  EXPECT_EQ(urdf.find(close), std::string::npos);
  // Links without <inertial> (Go2's calflower) stay massless, as in the URDF: MuJoCo would
  // give them the mass of their collision geometry at 1000 kg/m^3.
  const size_t tag = urdf.find("<robot");
  EXPECT_NE(tag, std::string::npos);
  urdf.insert(urdf.find('>', tag) + 1,
              "<mujoco><compiler fusestatic=\"false\" discardvisual=\"true\" "
              "inertiafromgeom=\"false\"/></mujoco>");
  return urdf;
}

mjModel* LoadUrdfUnfused(const std::string& robot) {
  const std::string path = testing::TempDir() + "/" + robot + "_unfused.urdf";
  std::ofstream(path) << UnfusedUrdf(robot);
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  EXPECT_NE(m, nullptr) << err;
  return m;
}

mjModel* LoadOurs(const std::string& robot) {
  char err[1000] = "";
  mjModel* m = mj_loadXML(ModelPath(robot, robot + ".xml").c_str(), nullptr, err, sizeof(err));
  EXPECT_NE(m, nullptr) << err;
  return m;
}

YAML::Node RobotYaml(const std::string& robot) {
  return YAML::LoadFile(ModelPath(robot, "robot.yaml"))["robot"];
}

// The names of RobotParams' fields (a section by its name only).
struct FieldNames {
  std::set<std::string> names;
  template <class T, class... Rest>
  void operator()(const char* name, T&, Rest&&...) {
    names.insert(name);
  }
  template <class T>
  void operator()(const char* name, T&, std::initializer_list<const char*>) {
    names.insert(name);
  }
  template <class S>
  void section(const char* name, S&) {
    names.insert(name);
  }
};

// The robot as every verb loads it (system/config.h: robot.yaml under the robot section; the loader
// refuses a robot file that leaves a figure out or has an unknown one).
RobotParams ParamsFromYaml(const std::string& robot) {
  return LoadConfigOrDefault("", robot).robot;
}

// Sets the 12 leg joints of `m` (found by name; works for both our model and the URDF import).
void SetLegs(const mjModel* m, mjData* d, const std::array<Eigen::Vector3d, 4>& q) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) {
      const int jid = Id(m, mjOBJ_JOINT, std::string(kLegs[i]) + "_" + kJoints[j] + "_joint");
      ASSERT_GE(jid, 0);
      d->qpos[m->jnt_qposadr[jid]] = q[i](j);
    }
}

std::array<Eigen::Vector3d, 4> AllLegs(const Eigen::Vector3d& q) {
  return {q, q, q, q};
}

class RobotModel : public testing::TestWithParam<RobotCase> {};

TEST_P(RobotModel, BodiesMatchUrdfWithFixedLinksLumped) {
  const RobotCase& rc = GetParam();
  mjModel* urdf = LoadUrdfUnfused(rc.name);
  mjModel* ours = LoadOurs(rc.name);
  ASSERT_TRUE(urdf && ours);
  EXPECT_EQ(urdf->nbody, 1 + rc.urdf_links);  // the importer kept every link a body
  const auto ref = LumpBodies(urdf);
  const auto got = LumpBodies(ours);
  ASSERT_EQ(ref.size(), 13u);
  ASSERT_EQ(got.size(), 13u);
  double total = 0.0;
  for (const auto& [name, r] : ref) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(got.count(name));
    const Lumped& g = got.at(name);
    EXPECT_NEAR(g.mass, r.mass, 1e-9);
    EXPECT_LT((g.com - r.com).norm(), 1e-8);
    // MuJoCo diagonalises each inertia iteratively (and stores principal axes), so the
    // round trip is exact to ~5e-7 relative, not to machine precision (a lumping
    // error, e.g. a rotor 1 cm off, would be ~1e-5 absolute).
    const double tol = 1e-10 + 2e-6 * r.inertia.cwiseAbs().maxCoeff();
    EXPECT_LT((g.inertia - r.inertia).cwiseAbs().maxCoeff(), tol) << g.inertia << "\nvs\n"
                                                                  << r.inertia;
    total += g.mass;
  }
  EXPECT_NEAR(total, mj_getTotalmass(urdf), 1e-9);  // the URDF's sum, nothing lost
  EXPECT_NEAR(mj_getTotalmass(ours), mj_getTotalmass(urdf), 1e-9);
  EXPECT_NEAR(mj_getTotalmass(ours), rc.mass, 1e-9);
  EXPECT_NEAR(ParamsFromYaml(rc.name).mass, rc.mass, 1e-9);
  mj_deleteModel(urdf);
  mj_deleteModel(ours);
}

TEST_P(RobotModel, JointsLimitsAndLegGeometryMatchUrdf) {
  const RobotCase& rc = GetParam();
  mjModel* urdf = LoadUrdfUnfused(rc.name);
  mjModel* ours = LoadOurs(rc.name);
  ASSERT_TRUE(urdf && ours);
  const RobotParams rp = ParamsFromYaml(rc.name);
  mjData* du = mj_makeData(urdf);
  mjData* dm = mj_makeData(ours);
  mj_forward(urdf, du);
  mj_forward(ours, dm);
  EXPECT_EQ(ours->njnt, 13);  // free + 12
  EXPECT_EQ(ours->nu, 12);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) {
      const std::string name = std::string(kLegs[i]) + "_" + kJoints[j] + "_joint";
      SCOPED_TRACE(name);
      const int ju = Id(urdf, mjOBJ_JOINT, name);
      const int jm = Id(ours, mjOBJ_JOINT, name);
      ASSERT_GE(ju, 0);
      ASSERT_GE(jm, 0);
      // Controller joint index 3 i + j is MuJoCo dof 6 + 3 i + j and actuator 3 i + j.
      EXPECT_EQ(ours->jnt_dofadr[jm], 6 + 3 * i + j);
      EXPECT_EQ(ours->actuator_trnid[2 * (3 * i + j)], jm);
      EXPECT_EQ(ours->jnt_limited[jm], urdf->jnt_limited[ju]);
      EXPECT_EQ(ours->jnt_limited[jm], j != 1 || rc.thigh_limited);
      const std::array<double, 2>& range = j == 0   ? rc.hip_range
                                           : j == 2 ? rc.calf_range
                                           : i < 2  ? rc.thigh_front_range
                                                    : rc.thigh_rear_range;
      if (ours->jnt_limited[jm]) {
        EXPECT_NEAR(ours->jnt_range[2 * jm], urdf->jnt_range[2 * ju], kDigits);
        EXPECT_NEAR(ours->jnt_range[2 * jm + 1], urdf->jnt_range[2 * ju + 1], kDigits);
        EXPECT_NEAR(ours->jnt_range[2 * jm], range[0], kDigits);
        EXPECT_NEAR(ours->jnt_range[2 * jm + 1], range[1], kDigits);
      }
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(ours->jnt_axis[3 * jm + k], urdf->jnt_axis[3 * ju + k], 1e-12);
      // Joint offsets from the parent joint (or trunk origin), in the trunk frame at q = 0.
      const int bu = urdf->jnt_bodyid[ju], bm = ours->jnt_bodyid[jm];
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(ours->body_pos[3 * bm + k], urdf->body_pos[3 * bu + k], 1e-12);
      const double limit = j == 2 ? rc.calf_torque : rc.hip_thigh_torque;
      EXPECT_NEAR(ours->actuator_ctrlrange[2 * (3 * i + j)], -limit, 1e-12);
      EXPECT_NEAR(ours->actuator_ctrlrange[2 * (3 * i + j) + 1], limit, 1e-12);
    }
    // Leg lengths and offsets against robot.yaml (what planner and kinematics use).
    const std::string leg = kLegs[i];
    const int hip = Id(ours, mjOBJ_BODY, leg + "_hip");
    const int thigh = Id(ours, mjOBJ_BODY, leg + "_thigh");
    const int calf = Id(ours, mjOBJ_BODY, leg + "_calf");
    const int foot = Id(ours, mjOBJ_GEOM, leg + "_foot");
    const int foot_u = Id(urdf, mjOBJ_BODY, leg + "_foot");  // the URDF's foot link
    ASSERT_GE(foot_u, 0);
    EXPECT_NEAR(std::abs(ours->body_pos[3 * hip]), rp.hip_x, 1e-12);
    EXPECT_NEAR(std::abs(ours->body_pos[3 * hip + 1]), rp.hip_y, 1e-12);
    EXPECT_EQ(ours->body_pos[3 * hip + 2], 0.0);
    EXPECT_NEAR(std::abs(ours->body_pos[3 * thigh + 1]), rp.thigh_offset_y, 1e-12);
    EXPECT_NEAR(Eigen::Vector3d(ours->body_pos + 3 * calf).norm(), rp.thigh_length, 1e-12);
    EXPECT_NEAR(Eigen::Vector3d(urdf->body_pos + 3 * foot_u).norm(), rp.calf_length, 1e-12);
    EXPECT_NEAR(ours->geom_size[3 * foot], rp.foot_radius, 1e-12);
    // Against the stated figures.
    EXPECT_NEAR(std::abs(ours->body_pos[3 * hip]), rc.hip_x, 1e-12);
    EXPECT_NEAR(std::abs(ours->body_pos[3 * hip + 1]), rc.hip_y, 1e-12);
    EXPECT_NEAR(rp.thigh_offset_y, rc.thigh_offset_y, 1e-12);
    EXPECT_NEAR(rp.thigh_length, rc.link_length, 1e-12);
    EXPECT_NEAR(rp.calf_length, rc.link_length, 1e-12);
    EXPECT_NEAR(rp.foot_radius, rc.foot_radius, 1e-12);
  }
  const int trunk_geom = Id(ours, mjOBJ_GEOM, "trunk");
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(2 * ours->geom_size[3 * trunk_geom + k], rc.trunk_box[k], 1e-12);
    EXPECT_EQ(ours->geom_pos[3 * trunk_geom + k], 0.0);
  }
  EXPECT_NEAR(2 * ours->geom_size[3 * trunk_geom], rp.trunk_length, 1e-12);
  EXPECT_NEAR(2 * ours->geom_size[3 * trunk_geom + 1], rp.trunk_width, 1e-12);
  EXPECT_NEAR(2 * ours->geom_size[3 * trunk_geom + 2], rp.trunk_height, 1e-12);
  EXPECT_NEAR(ours->geom_size[3 * trunk_geom + 2], rp.contact_height, 1e-12);
  EXPECT_NEAR(rp.hip_thigh_torque_limit, rc.hip_thigh_torque, 1e-12);
  EXPECT_NEAR(rp.calf_torque_limit, rc.calf_torque, 1e-12);
  EXPECT_NEAR(rp.hip_thigh_speed_limit, rc.hip_thigh_speed, 1e-12);
  EXPECT_NEAR(rp.calf_speed_limit, rc.calf_speed, 1e-12);
  mj_deleteData(du);
  mj_deleteData(dm);
  mj_deleteModel(urdf);
  mj_deleteModel(ours);
}

// Every geom of ours but the capsules (Aliengo's thigh and calf: ours) is one of the URDF's
// collision geoms: same shape, size and pose in the trunk frame, at q = 0 and at a bent pose.
TEST_P(RobotModel, CollisionGeometryIsTheUrdfs) {
  const RobotCase& rc = GetParam();
  mjModel* urdf = LoadUrdfUnfused(rc.name);
  mjModel* ours = LoadOurs(rc.name);
  ASSERT_TRUE(urdf && ours);
  mjData* du = mj_makeData(urdf);
  mjData* dm = mj_makeData(ours);
  for (const Eigen::Vector3d& q : {Eigen::Vector3d(0, 0, -1.0), Eigen::Vector3d(0.3, 0.9, -1.8)}) {
    SetLegs(urdf, du, AllLegs(q));
    SetLegs(ours, dm, AllLegs(q));
    mj_forward(urdf, du);
    mj_forward(ours, dm);
    int matched = 0;
    for (int g = 0; g < ours->ngeom; ++g) {
      if (ours->geom_type[g] == mjGEOM_CAPSULE) continue;
      const std::string name = mj_id2name(ours, mjOBJ_GEOM, g);
      SCOPED_TRACE(name);
      const Eigen::Vector3d p = InTrunk(ours, dm, dm->geom_xpos + 3 * g);
      const Eigen::Matrix3d R =
          Mat(dm->xmat + 9 * TrunkBody(ours)).transpose() * Mat(dm->geom_xmat + 9 * g);
      int found = 0;
      for (int h = 0; h < urdf->ngeom; ++h) {
        if (urdf->geom_type[h] != ours->geom_type[g]) continue;
        if ((Eigen::Vector3d(urdf->geom_size + 3 * h) - Eigen::Vector3d(ours->geom_size + 3 * g))
                .cwiseAbs()
                .maxCoeff() > 1e-12)
          continue;
        if ((InTrunk(urdf, du, du->geom_xpos + 3 * h) - p).norm() > 1e-9) continue;
        const Eigen::Matrix3d Ru =
            Mat(du->xmat + 9 * TrunkBody(urdf)).transpose() * Mat(du->geom_xmat + 9 * h);
        // Spheres: any axes; cylinders: the axis up to its sign; boxes: each axis up to sign.
        const Eigen::Matrix3d C = (R.transpose() * Ru).cwiseAbs();
        const bool same_axes =
            ours->geom_type[g] == mjGEOM_SPHERE ||
            (ours->geom_type[g] == mjGEOM_CYLINDER
                 ? std::abs(C(2, 2) - 1.0) < 1e-9
                 : (C - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9);
        found += same_axes;
      }
      EXPECT_EQ(found, 1);
      ++matched;
    }
    // Aliengo: trunk box, 4 hip cylinders, 4 foot spheres; Go2 also the head (2), the thigh
    // boxes and the calves' three cylinders.
    EXPECT_EQ(matched, rc.name == "go2" ? 3 + 4 * 6 : 1 + 4 * 2);
  }
  mj_deleteData(du);
  mj_deleteData(dm);
  mj_deleteModel(urdf);
  mj_deleteModel(ours);
}

// robot.yaml: the fields of RobotParams plus the new ones, equal to what the MJCF holds.
TEST_P(RobotModel, RobotYamlMatchesMjcf) {
  const RobotCase& rc = GetParam();
  const YAML::Node y = RobotYaml(rc.name);
  ASSERT_TRUE(y.IsMap());
  // Keys: exactly RobotParams' fields and the new ones.
  FieldNames fields;
  RobotParams{}.visit(fields);
  std::set<std::string> expected = fields.names;
  expected.erase("name");  // the robot's name is the folder's, not the file's
  std::set<std::string> keys;
  for (const auto& kv : y) keys.insert(kv.first.as<std::string>());
  EXPECT_EQ(keys, expected);
  mjModel* ours = LoadOurs(rc.name);
  ASSERT_TRUE(ours);
  const RobotParams rp = ParamsFromYaml(rc.name);
  EXPECT_NEAR(rp.mass, mj_getTotalmass(ours), 1e-9);
  const int thigh = Id(ours, mjOBJ_BODY, "FR_thigh");
  const int calf = Id(ours, mjOBJ_BODY, "FR_calf");
  for (const char* leg : kLegs) {  // every leg's link: same mass, same sagittal CoM
    SCOPED_TRACE(leg);
    const int t = Id(ours, mjOBJ_BODY, std::string(leg) + "_thigh");
    const int c = Id(ours, mjOBJ_BODY, std::string(leg) + "_calf");
    EXPECT_NEAR(ours->body_mass[t], rp.thigh_mass, 1e-12);
    EXPECT_NEAR(ours->body_ipos[3 * t], rp.thigh_com_x, 1e-12);
    EXPECT_NEAR(ours->body_ipos[3 * t + 2], rp.thigh_com_z, 1e-12);
    EXPECT_NEAR(ours->body_mass[c], rp.calf_mass, 1e-12);
    EXPECT_NEAR(ours->body_ipos[3 * c], rp.calf_com_x, 1e-12);
    EXPECT_NEAR(ours->body_ipos[3 * c + 2], rp.calf_com_z, 1e-12);
  }
  EXPECT_GT(ours->body_mass[thigh], 0.0);
  EXPECT_GT(ours->body_mass[calf], 0.0);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) {
      const std::string joint = std::string(kLegs[i]) + "_" + kJoints[j] + "_joint";
      SCOPED_TRACE(joint);
      const int jid = Id(ours, mjOBJ_JOINT, joint);
      const char* key = j == 0   ? "hip_range"
                        : j == 2 ? "calf_range"
                        : i < 2  ? "thigh_front_range"
                                 : "thigh_rear_range";
      const auto range = y[key].as<std::array<double, 2>>();
      if (ours->jnt_limited[jid]) {
        EXPECT_NEAR(range[0], ours->jnt_range[2 * jid], 1e-12);
        EXPECT_NEAR(range[1], ours->jnt_range[2 * jid + 1], 1e-12);
      } else {
        EXPECT_EQ(range[0], -6.2832);
        EXPECT_EQ(range[1], 6.2832);
      }
      const double tau = j == 2 ? rp.calf_torque_limit : rp.hip_thigh_torque_limit;
      EXPECT_NEAR(ours->actuator_ctrlrange[2 * (3 * i + j) + 1], tau, 1e-12);
      const double armature = y[j == 2 ? "armature_calf" : "armature_hip_thigh"].as<double>();
      EXPECT_NEAR(ours->dof_armature[ours->jnt_dofadr[jid]], armature, 1e-12);
    }
  EXPECT_NEAR(y["hip_range"][1].as<double>(), GetParam().hip_range[1], kDigits);
  EXPECT_NEAR(y["calf_range"][0].as<double>(), GetParam().calf_range[0], kDigits);
  mj_deleteModel(ours);
}

// The whole-robot CoM (trunk frame) and composite inertia about it with every leg at q_leg,
// from MuJoCo: the CoM from subtree_com; the inertia summed twice, from cinert (MuJoCo's own
// com-based inertias) and from body_inertia, ximat and xipos (parallel axes).
struct Composite {
  Eigen::Vector3d com;
  Eigen::Matrix3d inertia, inertia_cinert;
};

Composite MuJoCoComposite(const mjModel* m, const Eigen::Vector3d& q_leg) {
  mjData* d = mj_makeData(m);
  SetLegs(m, d, AllLegs(q_leg));
  mj_forward(m, d);
  const int t = TrunkBody(m);
  const Eigen::Matrix3d R_WB = Mat(d->xmat + 9 * t);
  const Eigen::Vector3d com_W(d->subtree_com + 3 * t);
  Composite c;
  c.com = R_WB.transpose() * (com_W - Eigen::Vector3d(d->xpos + 3 * t));
  Eigen::Matrix3d I_W = Eigen::Matrix3d::Zero(), I_cinert = Eigen::Matrix3d::Zero();
  for (int b = 0; b < m->nbody; ++b) {
    if (m->body_rootid[b] != t) continue;
    const Eigen::Matrix3d R = Mat(d->ximat + 9 * b);
    const Eigen::Vector3d r = Eigen::Vector3d(d->xipos + 3 * b) - com_W;
    I_W += R * Eigen::Vector3d(m->body_inertia + 3 * b).asDiagonal() * R.transpose() +
           m->body_mass[b] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    const double* ci = d->cinert + 10 * b;  // (xx, yy, zz, xy, xz, yz, m c, m)
    Eigen::Matrix3d I;
    I << ci[0], ci[3], ci[4], ci[3], ci[1], ci[5], ci[4], ci[5], ci[2];
    I_cinert += I;
  }
  c.inertia = R_WB.transpose() * I_W * R_WB;
  c.inertia_cinert = R_WB.transpose() * I_cinert * R_WB;
  mj_deleteData(d);
  return c;
}

TEST_P(RobotModel, TakeoffAndCrouchComAndInertiaMatchMuJoCo) {
  const RobotCase& rc = GetParam();
  const YAML::Node y = RobotYaml(rc.name);
  const RobotParams rp = ParamsFromYaml(rc.name);
  mjModel* ours = LoadOurs(rc.name);
  ASSERT_TRUE(ours);
  ASSERT_EQ(ours->body_rootid[TrunkBody(ours)], TrunkBody(ours));  // the trunk is the root
  const LegKinematics kin(rp);
  const double reach = rp.thigh_length + rp.calf_length;
  // Take-off: every foot straight below its hip at 0.8 of the reach, knee backward.
  const Eigen::Vector3d q_takeoff = kin.StandJoints(0.8 * reach);
  EXPECT_LT(q_takeoff(2), 0.0);
  for (int leg = 0; leg < 4; ++leg) {
    const Eigen::Vector3d p = kin.FootPosition(leg, q_takeoff) - kin.HipPosition(leg);
    EXPECT_NEAR(p.x(), 0.0, 1e-12);
    EXPECT_NEAR(p.z(), -0.8 * reach, 1e-12);
  }
  const Composite t = MuJoCoComposite(ours, q_takeoff);
  EXPECT_LT((t.inertia - t.inertia_cinert).cwiseAbs().maxCoeff(), 1e-9) << t.inertia << "\nvs\n"
                                                                        << t.inertia_cinert;
  EXPECT_NEAR(rp.takeoff_com_x, t.com.x(), 1e-6);
  EXPECT_NEAR(rp.takeoff_com_z, t.com.z(), 1e-6);
  EXPECT_NEAR(rp.inertia_xx, t.inertia(0, 0), 1e-6);
  EXPECT_NEAR(rp.inertia_yy, t.inertia(1, 1), 1e-6);
  EXPECT_NEAR(rp.inertia_zz, t.inertia(2, 2), 1e-6);
  // Crouch: the same at 0.5 of the reach.
  const Composite c = MuJoCoComposite(ours, kin.StandJoints(0.5 * reach));
  EXPECT_NEAR(y["crouch_com_x"].as<double>(), c.com.x(), 1e-6);
  EXPECT_NEAR(y["crouch_com_z"].as<double>(), c.com.z(), 1e-6);
  // The pose matters (the check could fail): the legs fold, the CoM moves up by millimetres.
  EXPECT_GT(c.com.z() - t.com.z(), 1e-3);
  mj_deleteModel(ours);
}

// Feet from the project's leg kinematics (RobotParams from robot.yaml) against MuJoCo's forward
// kinematics of the URDF (its foot links), and our MJCF's foot spheres against the URDF's.
TEST_P(RobotModel, FeetMatchLegKinematics) {
  const RobotCase& rc = GetParam();
  const RobotParams rp = ParamsFromYaml(rc.name);
  const LegKinematics kin(rp);
  mjModel* urdf = LoadUrdfUnfused(rc.name);
  mjModel* ours = LoadOurs(rc.name);
  ASSERT_TRUE(urdf && ours);
  mjData* du = mj_makeData(urdf);
  mjData* dm = mj_makeData(ours);
  const std::array<Eigen::Vector3d, 4> poses[] = {
      AllLegs({0.0, 0.0, -1.0}),
      AllLegs(kin.StandJoints(0.8 * (rp.thigh_length + rp.calf_length))),
      {Eigen::Vector3d(0.2, 0.7, -1.4), Eigen::Vector3d(-0.3, 1.2, -2.0),
       Eigen::Vector3d(0.1, -0.3, -1.0), Eigen::Vector3d(-0.5, 2.0, -2.5)},
  };
  for (const auto& q : poses) {
    SetLegs(urdf, du, q);
    SetLegs(ours, dm, q);
    mj_forward(urdf, du);
    mj_forward(ours, dm);
    for (int leg = 0; leg < 4; ++leg) {
      SCOPED_TRACE(std::string(kLegs[leg]) + " at " + std::to_string(q[leg](0)) + " " +
                   std::to_string(q[leg](1)) + " " + std::to_string(q[leg](2)));
      const int foot_u = Id(urdf, mjOBJ_BODY, std::string(kLegs[leg]) + "_foot");
      const Eigen::Vector3d p_urdf = InTrunk(urdf, du, du->xpos + 3 * foot_u);
      EXPECT_LT((kin.FootPosition(leg, q[leg]) - p_urdf).norm(), 1e-12)
          << kin.FootPosition(leg, q[leg]).transpose() << " vs " << p_urdf.transpose();
      // The foot sphere: the URDF foot link's collision, ours.
      int sphere_u = -1;
      for (int g = 0; g < urdf->ngeom; ++g)
        if (urdf->geom_bodyid[g] == foot_u && urdf->geom_type[g] == mjGEOM_SPHERE) sphere_u = g;
      ASSERT_GE(sphere_u, 0);
      const int sphere = Id(ours, mjOBJ_GEOM, std::string(kLegs[leg]) + "_foot");
      EXPECT_LT((InTrunk(ours, dm, dm->geom_xpos + 3 * sphere) -
                 InTrunk(urdf, du, du->geom_xpos + 3 * sphere_u))
                    .norm(),
                1e-12);
    }
  }
  mj_deleteData(du);
  mj_deleteData(dm);
  mj_deleteModel(urdf);
  mj_deleteModel(ours);
}

TEST_P(RobotModel, SceneHasSensorsBallAndContactOptions) {
  const RobotCase& rc = GetParam();
  Config config = LoadConfigOrDefault("");
  config.sim.scene = "models/" + rc.name + "/scene.xml";
  Simulation sim(SimSetupOf(config));
  const mjModel* m = sim.handles().m;
  EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_DOUBLE_EQ(m->opt.impratio, config.sim.impratio);
  EXPECT_DOUBLE_EQ(m->opt.timestep, config.sim.timestep);
  for (const char* s : {"imu_quat", "imu_gyro", "imu_acc", "FR_foot_touch", "FL_foot_touch",
                        "RR_foot_touch", "RL_foot_touch"})
    EXPECT_GE(mj_name2id(m, mjOBJ_SENSOR, s), 0) << s;
  const int ball = mj_name2id(m, mjOBJ_BODY, "ball");
  ASSERT_GE(ball, 0);
  EXPECT_NEAR(m->body_mass[ball], 0.057, 1e-12);
  EXPECT_NEAR(m->geom_size[3 * mj_name2id(m, mjOBJ_GEOM, "ball")], 0.0335, 1e-12);
  EXPECT_GE(mj_name2id(m, mjOBJ_PAIR, "ball_trunk"), 0);
  // Robot total mass unchanged by the scene (ball is a separate tree).
  EXPECT_NEAR(m->body_subtreemass[mj_name2id(m, mjOBJ_BODY, "trunk")], rc.mass, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Robots, RobotModel, testing::Values(kAliengo, kGo2),
                         [](const testing::TestParamInfo<RobotCase>& param_info) {
                           return param_info.param.name;
                         });

}  // namespace
}  // namespace bbq
