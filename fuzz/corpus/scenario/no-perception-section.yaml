system: epipolar-homing
