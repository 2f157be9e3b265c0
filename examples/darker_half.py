"""A driver in a few lines for drive.mode = python: drive ahead and turn away from the darker
half of the ground, where rocks and their shadows are (they are darker than the regolith)."""
import numpy as np

GAIN = 0.1  # turn per grey level of difference between the halves' means: 10 levels turn fully


def policy(obs):
    ground = obs.gray[obs.gray.shape[0] // 2 :].astype(np.float32)  # below the horizon
    half = ground.shape[1] // 2
    left, right = ground[:, :half].mean(), ground[:, half:].mean()
    turn = np.clip(GAIN * (left - right), -1.0, 1.0)  # darker on the left: turn right (< 0)
    return 1.0, float(turn)
