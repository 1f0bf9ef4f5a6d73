// bbq config [--config FILE]: print the effective configuration, and as comments after it the
// robot figures derived from the robot's description (README "Robots").
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "apps/bbq/commands.h"
#include "bbq/plan/planner.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq::app {
namespace {

std::string DerivedFigures(const Config& c) {
  const RobotParams& r = c.robot;
  const PlannerSetup setup = MakePlannerSetup(c);
  const PlanStart crouched = CrouchedStartOf(setup);
  const JumpProblemData d = MakeProblemData(setup);
  char buf[2048];
  std::snprintf(
      buf, sizeof buf,
      "# Derived from the robot's description (models/%s/robot.yaml; not keys of the file):\n"
      "#   leg length l1 + l2: %.4g m; stand / crouch / rest hip-to-foot: %.4g / %.4g / %.4g m\n"
      "#   crouched start (the planner's, no measurement): CoM z %.4g m, feet x %+.4g / %+.4g m\n"
      "#   planner: hips at x %+.4g / %+.4g m, z %+.4g m from the CoM; leg reach %.4g-%.4g m;\n"
      "#     hit within |l| <= %.4g m of the CoM along the trunk; CoM to trunk top %.4g m\n"
      "#   MPC model: mass %.5g kg, inertia diag(%.4g, %.4g, %.4g) kg m^2; rotor inertia %.4g / "
      "%.4g kg m^2\n"
      "#   landing feet (flight): x %+.4g m, |y| %.4g m; scene %s\n",
      r.name.c_str(), r.leg_length(), c.control.stand.StandHeight(r),
      c.control.stand.CrouchHeight(r), c.control.land.RestHeight(r), crouched.state(1),
      crouched.foot_front_x, crouched.foot_rear_x, d.hip_front_x, d.hip_rear_x, d.hip_z,
      d.leg_length_min, d.leg_length_max, d.hit_l_max, d.ball.contact_height, r.mass,
      r.inertia_xx, r.inertia_yy, r.inertia_zz, r.armature_hip_thigh, r.armature_calf, r.hip_x,
      r.hip_y + r.thigh_offset_y, SceneOf(c).c_str());
  return buf;
}

}  // namespace

void RegisterConfig(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("config", "print the effective configuration (YAML)");
  cmd->add_option("--config", *file, "YAML file loaded on top of config/default.yaml");
  Verbs().push_back({cmd, [file] {
                       const Config config = LoadVerbConfig(*file);
                       std::cout << DumpConfig(config) << DerivedFigures(config);
                       return 0;
                     }});
}

}  // namespace bbq::app
