// The names and detail formats of the behaviours' trace notes (BehaviourContext::Note) that the
// trial observers read (app/trials/pick_observer.cc, app/trials/failure_diagnosis.cc), and the
// guards a trial's verdict answers from the world (app/trials/trial_verdict.cc). The behaviours
// register and note with these constants, the observers compare with them: one spelling, so a
// rename cannot leave a reader matching a name no behaviour writes any more.
// (The note of a behaviour is its registered name.)
#pragma once

namespace sortie::app::note {

// Notes (TraceRecord::event of a kNote record).
inline constexpr char kVisualServoPrePick[] = "visual_servo_pre_pick";  // "marker M effector ..."
inline constexpr char kPokeGrasp[] = "poke_grasp";                      // "plate ..." or refused
inline constexpr char kGripperEngaged[] = "gripper_engaged";            // "package M" or "contact"
inline constexpr char kGripperRelease[] = "gripper_release";            // "package M released: .."
inline constexpr char kObjectDropped[] = "object_dropped";              // "package M"
inline constexpr char kPackageLeft[] = "package_left";  // "package M at its slot" or "... away
                                                        // from a slot": released, switch clear
inline constexpr char kAbortControllers[] = "abort_controllers";
inline constexpr char kControllerCritical[] = "controller_critical";  // controllers::ToString of
                                                                      // the critical reason
inline constexpr char kMocapLost[] = "mocap_lost";                    // "no pose for T s"

// Detail formats: a note that names a package or a marker starts with one of these prefixes and
// the id; a behaviour that could not act starts its detail with kRefused.
inline constexpr char kPackagePrefix[] = "package ";
inline constexpr char kMarkerPrefix[] = "marker ";
inline constexpr char kRefused[] = "refused";
// poke_grasp's detail when no package was selected to grasp (not an attempt).
inline constexpr char kNoPackageSelected[] = "refused: no package selected";

}  // namespace sortie::app::note

namespace sortie::app::guard {

// Guards that a trial's verdict answers from the simulated world (app/trials/trial_verdict.h,
// ObservedGuard), registered by app/behaviours/packages.cc.
inline constexpr char kAllPlaced[] = "all_placed";
inline constexpr char kSomePlaced[] = "some_placed";

}  // namespace sortie::app::guard
