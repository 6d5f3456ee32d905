"""Tiny tanh networks on flat weights, softmax action selection and the actor-critic learners."""
