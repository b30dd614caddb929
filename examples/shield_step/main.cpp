// A program of its own on the installed beliefguard library: load a model and its safety spec,
// decide the first step at the start belief, execute the decided joint action, update the
// belief by what was observed, and decide again.
//   shield_step MODEL SPEC OBSERVATION   (OBSERVATION: a joint observation, names or an index)
#include <beliefguard/belief/belief_filter.hpp>
#include <beliefguard/config/safety_spec.hpp>
#include <beliefguard/io/model_loader.hpp>
#include <beliefguard/sim/flat_mission.hpp>
#include <beliefguard/version.hpp>
#include <exception>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: shield_step MODEL SPEC OBSERVATION\n";
    return 2;
  }
  try {
    namespace bg = beliefguard;
    const bg::Mpomdp model = bg::load_model(argv[1]).model;
    const bg::SafetySpec spec = bg::load_safety_spec(argv[2], model);
    const bg::sim::FlatDecisionSettings settings{bg::constraints_for(spec, spec.algorithm, argv[2]),
                                                 spec.algorithm, spec.lookahead, spec.alpha0,
                                                 spec.fallback};
    std::cout << "beliefguard " << BELIEFGUARD_VERSION << '\n';

    bg::Belief b = model.start;
    const bg::DecisionReport first = bg::sim::decide_flat_step(model, settings, b, nullptr, {});
    std::cout << "step 0: h " << first.h << ", action " << model.joint_action_name(first.action)
              << (first.feasible ? "" : " (no admissible action: fallback)") << '\n';

    std::string why;
    const auto z = model.find_joint_observation(argv[3], &why);
    if (!z) {
      std::cerr << "OBSERVATION: " << why << '\n';
      return 2;
    }
    const bg::PreviousStep previous{b, *z};
    b = bg::update(model, b, first.action, *z);
    for (std::size_t q = 0; q < model.num_states(); ++q)
      std::cout << "P(" << model.states[q] << ") = " << b[static_cast<Eigen::Index>(q)] << '\n';
    const bg::DecisionReport next = bg::sim::decide_flat_step(model, settings, b, &previous, {});
    std::cout << "step 1: h " << next.h << ", action " << model.joint_action_name(next.action)
              << '\n';
    return 0;
  } catch (const std::exception& e) {
    std::cerr << e.what() << '\n';
    return 2;
  }
}
