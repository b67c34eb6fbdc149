// The ARKODE explicit Runge-Kutta time stepper (docs/sim.md, "State and integrator"):
// ERKStep with an embedded table, ARKODE's root finding on its dense output for the
// events, ERKStepReset at every restart. A one-step method restarts for the price of
// one right-hand side: the step size carries over, there is no history to rebuild.
#include <stdexcept>
#include <string>

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "ode_integrator.hpp"

namespace springbok::sim::detail {

namespace {

class ArkodeErkIntegrator final : public OdeIntegrator {
 public:
  explicit ArkodeErkIntegrator(LegDynamics& dynamics) : dyn_(dynamics) {
    const IntegratorConfig& ic = dyn_.cfg.integrator;
    if (SUNContext_Create(nullptr, &ctx_) != 0) throw std::runtime_error("SUNContext_Create failed");
    y_ = N_VNew_Serial(kNy, ctx_);
    // The stages' linear combinations in one pass (ERKStep's clones of y inherit it).
    if (N_VEnableFusedOps_Serial(y_, SUNTRUE) != 0) throw std::runtime_error("N_VEnableFusedOps_Serial failed");
    abstol_ = N_VNew_Serial(kNy, ctx_);
    double* at = N_VGetArrayPointer(abstol_);
    for (int i = 0; i < kNy; ++i) at[i] = i < kEBatt ? ic.absolute_tolerance_si : ic.energy_absolute_tolerance_j;
    N_VConst(0.0, y_);
    mem_ = ERKStepCreate(&ArkodeErkIntegrator::rhs, 0.0, y_, ctx_);
    if (!mem_) throw std::runtime_error("ERKStepCreate failed");
    check(ERKStepSVtolerances(mem_, ic.relative_tolerance, abstol_), "ERKStepSVtolerances");
    check(ERKStepSetUserData(mem_, this), "ERKStepSetUserData");
    check(ERKStepSetErrHandlerFn(mem_, &ArkodeErkIntegrator::error_handler, this), "ERKStepSetErrHandlerFn");
    check(ERKStepSetTableName(mem_, ic.erk_table.c_str()), "ERKStepSetTableName");
    check(ERKStepRootInit(mem_, kNumRoots, &ArkodeErkIntegrator::roots), "ERKStepRootInit");
    check(ERKStepSetNoInactiveRootWarn(mem_), "ERKStepSetNoInactiveRootWarn");
    check(ERKStepSetMaxHnilWarns(mem_, -1), "ERKStepSetMaxHnilWarns");
    check(ERKStepSetMaxNumSteps(mem_, ic.max_steps_per_tick), "ERKStepSetMaxNumSteps");
  }

  ~ArkodeErkIntegrator() override {
    if (mem_) ERKStepFree(&mem_);
    if (y_) N_VDestroy(y_);
    if (abstol_) N_VDestroy(abstol_);
    if (ctx_) SUNContext_Free(&ctx_);
  }

  double* y() override { return N_VGetArrayPointer(y_); }

  void restart(double t, double t_stop, bool event) override {
    // After an event the first step is estimated afresh (a slip's micro-slide, a
    // lift-off's first millimetres); after a command change the last step size holds.
    if (event) check(ERKStepSetInitStep(mem_, 0.0), "ERKStepSetInitStep");
    check(ERKStepReset(mem_, t, y_), "ERKStepReset");
    int dir[kNumRoots];
    dyn_.root_directions(dir);
    check(ERKStepSetRootDirection(mem_, dir), "ERKStepSetRootDirection");
    check(ERKStepSetStopTime(mem_, t_stop), "ERKStepSetStopTime");
  }

  void set_stop_time(double t_stop) override { check(ERKStepSetStopTime(mem_, t_stop), "ERKStepSetStopTime"); }

  StepOutcome step(double t_stop, double& t) override {
    const int flag = ERKStepEvolve(mem_, t_stop, y_, &t, ARK_ONE_STEP);
    if (flag < 0) {
      if (last_error_.empty()) last_error_ = "ERKStepEvolve failed with flag " + std::to_string(flag);
      return StepOutcome::kFailure;
    }
    if (flag == ARK_ROOT_RETURN) return StepOutcome::kRoot;
    if (flag == ARK_TSTOP_RETURN) return StepOutcome::kStopTime;
    return StepOutcome::kStep;
  }

  void root_info(int* found) override { ERKStepGetRootInfo(mem_, found); }
  const std::string& last_error() const override { return last_error_; }

 private:
  static void check(int flag, const char* what) {
    if (flag < 0) throw std::runtime_error(std::string("ARKODE setup failed: ") + what);
  }

  static void error_handler(int, const char* module, const char* function, char* msg, void* user) {
    auto* self = static_cast<ArkodeErkIntegrator*>(user);
    self->last_error_ = std::string(module) + "." + function + ": " + msg;
  }

  static int rhs(sunrealtype, N_Vector yv, N_Vector ydot, void* user) {
    auto* self = static_cast<ArkodeErkIntegrator*>(user);
    // Recoverable (1) when not finite: ARKODE retries a smaller step.
    return self->dyn_.rhs(N_VGetArrayPointer(yv), N_VGetArrayPointer(ydot)) ? 0 : 1;
  }

  static int roots(sunrealtype, N_Vector yv, sunrealtype* g, void* user) {
    static_cast<ArkodeErkIntegrator*>(user)->dyn_.root_values(N_VGetArrayPointer(yv), g);
    return 0;
  }

  LegDynamics& dyn_;
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr, abstol_ = nullptr;
  void* mem_ = nullptr;
  std::string last_error_;
};

}  // namespace

std::unique_ptr<OdeIntegrator> make_arkode_erk_integrator(LegDynamics& dynamics) {
  return std::make_unique<ArkodeErkIntegrator>(dynamics);
}

}  // namespace springbok::sim::detail
