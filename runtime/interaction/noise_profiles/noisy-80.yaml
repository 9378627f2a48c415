# Noise profile: each skill's level fitted to 80% atomic success. Written by
# `bench_skills.py --fit` from sweeps by `bench_skills.py --levels ... --json`.
target: 0.8
default: 2.047
trials: 20
command: benchmarks/bench_skills.py --trials 20 --levels 0 --jobs 2 --json runs/calib/sweep0.json;
  benchmarks/bench_skills.py --trials 20 --levels 0.25,0.5,1,1.5,2,3,4 --jobs 2 --json
  runs/calib/sweep.json; benchmarks/bench_skills.py --trials 20 --levels 6,8,12 --skills
  S2,S4,S6,S10,S11,S16,S18 --jobs 2 --json runs/calib/sweep_high.json; benchmarks/bench_skills.py
  --fit runs/calib/sweep0.json runs/calib/sweep.json runs/calib/sweep_high.json --target
  0.8 --write runtime/interaction/noise_profiles/noisy-80.yaml
skills:
  S1:
    instruction: pick up the alphabet soup
    level: 0.5
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 0.8
      1.0: 0.4
      1.5: 0.2
      2.0: 0.35
      3.0: 0.1
      4.0: 0.0
  S2:
    instruction: put the alphabet soup in the basket
    level: 3.0
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 1.0
      2.0: 1.0
      3.0: 0.8
      4.0: 0.6
      6.0: 0.4
      8.0: 0.45
      12.0: 0.2
  S3:
    instruction: pick up the cream cheese box
    level: 1.75
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.9
      1.5: 0.85
      2.0: 0.75
      3.0: 0.5
      4.0: 0.15
  S4:
    instruction: put the cream cheese box in the basket
    level: 6.286
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 1.0
      2.0: 1.0
      3.0: 1.0
      4.0: 1.0
      6.0: 0.85
      8.0: 0.5
      12.0: 0.4
  S5:
    instruction: pick up the tomato sauce
    level: 0.75
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 0.9
      1.0: 0.7
      1.5: 0.55
      2.0: 0.55
      3.0: 0.3
      4.0: 0.0
  S6:
    instruction: put the tomato sauce in the basket
    level: 2.25
    measured:
      0.0: 1.0
      0.25: 0.9
      0.5: 1.0
      1.0: 0.95
      1.5: 0.9
      2.0: 0.85
      3.0: 0.65
      4.0: 0.45
      6.0: 0.6
      8.0: 0.3
      12.0: 0.1
  S7:
    instruction: pick up the black bowl
    level: 3.0
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.95
      2.0: 1.0
      3.0: 0.8
      4.0: 0.55
  S8:
    instruction: put the black bowl on the plate
    level: 2.4
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.95
      2.0: 0.9
      3.0: 0.65
      4.0: 0.5
  S9:
    instruction: stack the black bowl on the black bowl
    level: 1.0
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.8
      1.5: 0.75
      2.0: 0.7
      3.0: 0.3
      4.0: 0.15
  S10:
    instruction: put the black bowl in the bottom drawer
    level: 6.0
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.85
      1.5: 0.9
      2.0: 0.95
      3.0: 0.85
      4.0: 0.85
      6.0: 0.8
      8.0: 0.55
      12.0: 0.3
  S11:
    instruction: close the bottom drawer
    level: 1.5
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.9
      1.5: 0.8
      2.0: 0.55
      3.0: 0.6
      4.0: 0.8
      6.0: 0.6
      8.0: 0.65
      12.0: 0.7
  S12:
    instruction: pick up the moka pot
    level: 1.0
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 0.95
      1.0: 0.8
      1.5: 0.7
      2.0: 0.7
      3.0: 0.4
      4.0: 0.15
  S13:
    instruction: put the moka pot on the stove
    level: 2.182
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.95
      2.0: 0.9
      3.0: 0.35
      4.0: 0.25
  S14:
    instruction: turn on the stove
    level: 1.143
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.9
      1.5: 0.55
      2.0: 0.55
      3.0: 0.5
      4.0: 0.25
  S15:
    instruction: pick up the butter
    level: 2.25
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.9
      2.0: 0.85
      3.0: 0.65
      4.0: 0.2
  S16:
    instruction: put the butter in the basket
    level: 6.333
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 1.0
      2.0: 1.0
      3.0: 1.0
      4.0: 0.95
      6.0: 0.85
      8.0: 0.55
      12.0: 0.25
  S17:
    instruction: pick up the chocolate pudding
    level: 1.5
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.95
      1.5: 0.8
      2.0: 0.8
      3.0: 0.45
      4.0: 0.35
  S18:
    instruction: put the chocolate pudding to the right of the plate
    level: 4.8
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 1.0
      2.0: 1.0
      3.0: 0.9
      4.0: 0.9
      6.0: 0.65
      8.0: 0.45
      12.0: 0.15
  S19:
    instruction: pick up the white mug
    level: 2.25
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.9
      2.0: 0.85
      3.0: 0.65
      4.0: 0.3
  S20:
    instruction: put the white mug on the left plate
    level: 2.333
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.85
      2.0: 0.85
      3.0: 0.7
      4.0: 0.55
  S21:
    instruction: pick up the yellow and white mug
    level: 2.0
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.95
      1.5: 0.95
      2.0: 0.8
      3.0: 0.65
      4.0: 0.4
  S22:
    instruction: put the yellow and white mug on the right plate
    level: 2.5
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.9
      2.0: 0.9
      3.0: 0.7
      4.0: 0.5
