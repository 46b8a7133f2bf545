"""Standard reinforcement learners on the right arm, the baselines of the learning benchmark.

``qtable`` (tabular Q-learning, :mod:`.qtable`) and ``mfec`` (model-free episodic control,
:mod:`.mfec`) share :mod:`.arm`: the discrete set of relative right-arm moves, what the engine
perceives of the arm (only through its own ``function_0005``/``function_0007`` readings), the
rewards since its previous tick, the decaying ε and the loop every learner runs on its timer.
"""
