// The controller of a battery pack or a ColorBot: it stands still; the loop functions set what its
// range-and-bearing device broadcasts (core/world_link.hpp's payload).
#include <argos3/core/control_interface/ci_controller.h>

namespace baldwin {

class TargetController : public argos::CCI_Controller {
 public:
  void Init(argos::TConfigurationNode&) override {}
  void ControlStep() override {}
  void Reset() override {}
  void Destroy() override {}
};

}  // namespace baldwin

using namespace argos;  // the registration macro names ARGoS's base class unqualified
using baldwin::TargetController;
REGISTER_CONTROLLER(TargetController, "baldwin_target_controller")
