// The CVODE time stepper (docs/sim.md, "State and integrator"): Adams-Moulton with a
// dense Newton or a fixed-point iteration in the rigid phases, BDF in compliant
// contact, CVODE's root finding for the events, CVodeReInit at every restart.
#include <stdexcept>
#include <string>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "ode_integrator.hpp"

namespace springbok::sim::detail {

namespace {

class CvodeIntegrator final : public OdeIntegrator {
 public:
  explicit CvodeIntegrator(LegDynamics& dynamics) : dyn_(dynamics) {
    const IntegratorConfig& ic = dyn_.cfg.integrator;
    if (SUNContext_Create(nullptr, &ctx_) != 0) throw std::runtime_error("SUNContext_Create failed");
    y_ = N_VNew_Serial(kNy, ctx_);
    abstol_ = N_VNew_Serial(kNy, ctx_);
    double* at = N_VGetArrayPointer(abstol_);
    for (int i = 0; i < kNy; ++i) at[i] = i < kEBatt ? ic.absolute_tolerance_si : ic.energy_absolute_tolerance_j;
    N_VConst(0.0, y_);
    adams_ = create(CV_ADAMS, ic.adams_solver == AdamsSolver::kNewton, A_adams_, LS_adams_, NLS_adams_);
    if (dyn_.cfg.contact.model == ContactModel::kCompliant) {
      SUNNonlinearSolver unused = nullptr;
      bdf_ = create(CV_BDF, true, A_bdf_, LS_bdf_, unused);
    }
    mem_ = adams_;
  }

  ~CvodeIntegrator() override {
    if (adams_) CVodeFree(&adams_);
    if (bdf_) CVodeFree(&bdf_);
    if (LS_adams_) SUNLinSolFree(LS_adams_);
    if (LS_bdf_) SUNLinSolFree(LS_bdf_);
    if (A_adams_) SUNMatDestroy(A_adams_);
    if (A_bdf_) SUNMatDestroy(A_bdf_);
    if (NLS_adams_) SUNNonlinSolFree(NLS_adams_);
    if (y_) N_VDestroy(y_);
    if (abstol_) N_VDestroy(abstol_);
    if (ctx_) SUNContext_Free(&ctx_);
  }

  double* y() override { return N_VGetArrayPointer(y_); }

  void restart(double t, double t_stop, bool) override {
    mem_ = (dyn_.phase == Phase::kCompliant && bdf_) ? bdf_ : adams_;
    check(CVodeReInit(mem_, t, y_), "CVodeReInit");
    int dir[kNumRoots];
    dyn_.root_directions(dir);
    check(CVodeSetRootDirection(mem_, dir), "CVodeSetRootDirection");
    check(CVodeSetStopTime(mem_, t_stop), "CVodeSetStopTime");
  }

  void set_stop_time(double t_stop) override { check(CVodeSetStopTime(mem_, t_stop), "CVodeSetStopTime"); }

  StepOutcome step(double t_stop, double& t) override {
    const int flag = CVode(mem_, t_stop, y_, &t, CV_ONE_STEP);
    if (flag < 0) {
      if (last_error_.empty()) last_error_ = "CVode failed with flag " + std::to_string(flag);
      return StepOutcome::kFailure;
    }
    if (flag == CV_ROOT_RETURN) return StepOutcome::kRoot;
    if (flag == CV_TSTOP_RETURN) return StepOutcome::kStopTime;
    return StepOutcome::kStep;
  }

  void root_info(int* found) override { CVodeGetRootInfo(mem_, found); }
  const std::string& last_error() const override { return last_error_; }

 private:
  static void check(int flag, const char* what) {
    if (flag < 0) throw std::runtime_error(std::string("CVODE setup failed: ") + what);
  }

  static void error_handler(int, const char* module, const char* function, char* msg, void* user) {
    auto* self = static_cast<CvodeIntegrator*>(user);
    self->last_error_ = std::string(module) + "." + function + ": " + msg;
  }

  static int rhs(sunrealtype, N_Vector yv, N_Vector ydot, void* user) {
    auto* self = static_cast<CvodeIntegrator*>(user);
    // Recoverable (1) when not finite: CVODE retries a smaller step.
    return self->dyn_.rhs(N_VGetArrayPointer(yv), N_VGetArrayPointer(ydot)) ? 0 : 1;
  }

  static int roots(sunrealtype, N_Vector yv, sunrealtype* g, void* user) {
    static_cast<CvodeIntegrator*>(user)->dyn_.root_values(N_VGetArrayPointer(yv), g);
    return 0;
  }

  void* create(int lmm, bool newton, SUNMatrix& A, SUNLinearSolver& LS, SUNNonlinearSolver& NLS) {
    const IntegratorConfig& ic = dyn_.cfg.integrator;
    void* cv = CVodeCreate(lmm, ctx_);
    if (!cv) throw std::runtime_error("CVodeCreate failed");
    check(CVodeInit(cv, &CvodeIntegrator::rhs, 0.0, y_), "CVodeInit");
    check(CVodeSVtolerances(cv, ic.relative_tolerance, abstol_), "CVodeSVtolerances");
    check(CVodeSetUserData(cv, this), "CVodeSetUserData");
    check(CVodeSetErrHandlerFn(cv, &CvodeIntegrator::error_handler, this), "CVodeSetErrHandlerFn");
    check(CVodeRootInit(cv, kNumRoots, &CvodeIntegrator::roots), "CVodeRootInit");
    check(CVodeSetNoInactiveRootWarn(cv), "CVodeSetNoInactiveRootWarn");
    check(CVodeSetMaxOrd(cv, lmm == CV_ADAMS ? ic.adams_max_order : ic.bdf_max_order), "CVodeSetMaxOrd");
    check(CVodeSetMaxHnilWarns(cv, -1), "CVodeSetMaxHnilWarns");
    if (newton) {
      A = SUNDenseMatrix(kNy, kNy, ctx_);
      LS = SUNLinSol_Dense(y_, A, ctx_);
      check(CVodeSetLinearSolver(cv, LS, A), "CVodeSetLinearSolver");
    } else {
      NLS = SUNNonlinSol_FixedPoint(y_, 0, ctx_);
      check(CVodeSetNonlinearSolver(cv, NLS), "CVodeSetNonlinearSolver");
    }
    return cv;
  }

  LegDynamics& dyn_;
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr, abstol_ = nullptr;
  void* adams_ = nullptr;
  void* bdf_ = nullptr;
  void* mem_ = nullptr;  // the active one
  SUNMatrix A_adams_ = nullptr, A_bdf_ = nullptr;
  SUNLinearSolver LS_adams_ = nullptr, LS_bdf_ = nullptr;
  SUNNonlinearSolver NLS_adams_ = nullptr;
  std::string last_error_;
};

}  // namespace

std::unique_ptr<OdeIntegrator> make_cvode_integrator(LegDynamics& dynamics) {
  return std::make_unique<CvodeIntegrator>(dynamics);
}

std::unique_ptr<OdeIntegrator> make_integrator(LegDynamics& dynamics) {
  switch (dynamics.cfg.integrator.method) {
    case IntegratorMethod::kCvode: return make_cvode_integrator(dynamics);
    case IntegratorMethod::kArkodeErk: return make_arkode_erk_integrator(dynamics);
  }
  throw std::logic_error("unknown integrator method");
}

}  // namespace springbok::sim::detail
