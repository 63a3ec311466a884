import numpy as np


class SmoothSignal:
    """A random smooth signal c0 + sum_k a_k sin(w_k t + phi_k) with its exact derivative."""

    def __init__(self, rng, centre=0.0, amplitude=0.1, terms=3):
        self.c0 = centre
        self.a = amplitude * rng.uniform(0.3, 1.0, terms) / terms
        self.w = rng.uniform(0.2, 1.5, terms)
        self.phi = rng.uniform(0, 2 * np.pi, terms)

    def __call__(self, t):
        return self.c0 + np.sum(self.a * np.sin(self.w * t + self.phi))

    def dot(self, t):
        return np.sum(self.a * self.w * np.cos(self.w * t + self.phi))
