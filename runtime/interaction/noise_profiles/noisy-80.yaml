# Noise profile: each skill's level fitted to 80% atomic success. Written by
# `bench_skills.py --fit` from sweeps by `bench_skills.py --levels ... --json`.
target: 0.8
default: 2.071
trials: 20
command: benchmarks/bench_skills.py --trials 20 --levels 0 --jobs 2 --json runs/calib/sweep0.json;
  benchmarks/bench_skills.py --trials 20 --levels 0.25,0.5,1,1.5,2,3,4 --jobs 2 --json
  runs/calib/sweep.json; benchmarks/bench_skills.py --trials 20 --levels 6,8,12 --skills
  S2,S4,S6,S10,S11,S16,S18 --jobs 2 --json runs/calib/sweep_high.json; benchmarks/bench_skills.py
  --around noisy-80 --factors 0.8,1,1.25 --trials 40 --seed 2000 --jobs 2 --json runs/calib/sweep_fine.json;
  benchmarks/bench_skills.py --fit runs/calib/sweep0.json runs/calib/sweep.json runs/calib/sweep_high.json
  runs/calib/sweep_fine.json --target 0.8 --write runtime/interaction/noise_profiles/noisy-80.yaml
skills:
  S1:
    instruction: pick up the alphabet soup
    level: 0.591
    measured:
      0.0: 1.0
      0.25: 1.0
      0.4: 0.975
      0.5: 0.867
      0.625: 0.775
      1.0: 0.4
      1.5: 0.2
      2.0: 0.35
      3.0: 0.1
      4.0: 0.0
    trials:
      0.0: 20
      0.25: 20
      0.4: 40
      0.5: 60
      0.625: 40
      1.0: 20
      1.5: 20
      2.0: 20
      3.0: 20
      4.0: 20
  S2:
    instruction: put the alphabet soup in the basket
    level: 2.718
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 1.0
      2.0: 1.0
      2.4: 0.875
      3.0: 0.733
      3.75: 0.725
      4.0: 0.6
      6.0: 0.4
      8.0: 0.45
      12.0: 0.2
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      2.0: 20
      2.4: 40
      3.0: 60
      3.75: 40
      4.0: 20
      6.0: 20
      8.0: 20
      12.0: 20
  S3:
    instruction: pick up the cream cheese box
    level: 1.964
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.9
      1.4: 0.95
      1.5: 0.85
      1.75: 0.925
      2.0: 0.75
      2.188: 0.8
      3.0: 0.5
      4.0: 0.15
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.4: 40
      1.5: 20
      1.75: 40
      2.0: 20
      2.188: 40
      3.0: 20
      4.0: 20
  S4:
    instruction: put the cream cheese box in the basket
    level: 6.191
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 1.0
      2.0: 1.0
      3.0: 1.0
      4.0: 1.0
      5.029: 0.975
      6.0: 0.85
      6.286: 0.775
      7.857: 0.55
      8.0: 0.5
      12.0: 0.4
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      2.0: 20
      3.0: 20
      4.0: 20
      5.029: 40
      6.0: 20
      6.286: 40
      7.857: 40
      8.0: 20
      12.0: 20
  S5:
    instruction: pick up the tomato sauce
    level: 0.938
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 0.9
      0.6: 0.95
      0.75: 0.95
      0.9375: 0.8
      1.0: 0.7
      1.5: 0.55
      2.0: 0.55
      3.0: 0.3
      4.0: 0.0
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      0.6: 40
      0.75: 40
      0.9375: 40
      1.0: 20
      1.5: 20
      2.0: 20
      3.0: 20
      4.0: 20
  S6:
    instruction: put the tomato sauce in the basket
    level: 2.411
    measured:
      0.0: 1.0
      0.25: 0.9
      0.5: 1.0
      1.0: 0.95
      1.5: 0.9
      1.8: 0.925
      2.0: 0.85
      2.25: 0.85
      2.812: 0.675
      3.0: 0.65
      4.0: 0.45
      6.0: 0.6
      8.0: 0.3
      12.0: 0.1
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      1.8: 40
      2.0: 20
      2.25: 40
      2.812: 40
      3.0: 20
      4.0: 20
      6.0: 20
      8.0: 20
      12.0: 20
  S7:
    instruction: pick up the black bowl
    level: 2.76
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.95
      2.0: 1.0
      2.4: 0.875
      3.0: 0.75
      3.75: 0.625
      4.0: 0.55
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      2.0: 20
      2.4: 40
      3.0: 60
      3.75: 40
      4.0: 20
  S8:
    instruction: put the black bowl on the plate
    level: 2.723
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.95
      1.92: 0.975
      2.0: 0.9
      2.4: 0.925
      3.0: 0.7
      4.0: 0.5
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      1.92: 40
      2.0: 20
      2.4: 40
      3.0: 60
      4.0: 20
  S9:
    instruction: stack the black bowl on the black bowl
    level: 1.375
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      0.8: 0.95
      1.0: 0.867
      1.25: 0.85
      1.5: 0.75
      2.0: 0.7
      3.0: 0.3
      4.0: 0.15
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      0.8: 40
      1.0: 60
      1.25: 40
      1.5: 20
      2.0: 20
      3.0: 20
      4.0: 20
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
      4.8: 0.875
      6.0: 0.8
      7.5: 0.625
      8.0: 0.55
      12.0: 0.3
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      2.0: 20
      3.0: 20
      4.0: 20
      4.8: 40
      6.0: 60
      7.5: 40
      8.0: 20
      12.0: 20
  S11:
    instruction: close the bottom drawer
    level: 1.594
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.9
      1.2: 0.9
      1.5: 0.833
      1.875: 0.7
      2.0: 0.55
      3.0: 0.6
      4.0: 0.8
      6.0: 0.6
      8.0: 0.65
      12.0: 0.7
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.2: 40
      1.5: 60
      1.875: 40
      2.0: 20
      3.0: 20
      4.0: 20
      6.0: 20
      8.0: 20
      12.0: 20
  S12:
    instruction: pick up the moka pot
    level: 1.381
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 0.95
      0.8: 0.925
      1.0: 0.883
      1.25: 0.95
      1.5: 0.7
      2.0: 0.7
      3.0: 0.4
      4.0: 0.15
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      0.8: 40
      1.0: 60
      1.25: 40
      1.5: 20
      2.0: 20
      3.0: 20
      4.0: 20
  S13:
    instruction: put the moka pot on the stove
    level: 2.121
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.95
      1.746: 0.925
      2.0: 0.9
      2.182: 0.75
      2.728: 0.55
      3.0: 0.35
      4.0: 0.25
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      1.746: 40
      2.0: 20
      2.182: 40
      2.728: 40
      3.0: 20
      4.0: 20
  S14:
    instruction: turn on the stove
    level: 1.048
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      0.9144: 0.825
      1.0: 0.9
      1.143: 0.7
      1.429: 0.675
      1.5: 0.55
      2.0: 0.55
      3.0: 0.5
      4.0: 0.25
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      0.9144: 40
      1.0: 20
      1.143: 40
      1.429: 40
      1.5: 20
      2.0: 20
      3.0: 20
      4.0: 20
  S15:
    instruction: pick up the butter
    level: 2.33
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.9
      1.8: 0.95
      2.0: 0.85
      2.25: 0.825
      2.812: 0.65
      3.0: 0.65
      4.0: 0.2
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      1.8: 40
      2.0: 20
      2.25: 40
      2.812: 40
      3.0: 20
      4.0: 20
  S16:
    instruction: put the butter in the basket
    level: 6.222
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 1.0
      2.0: 1.0
      3.0: 1.0
      4.0: 0.95
      5.066: 0.975
      6.0: 0.85
      6.333: 0.775
      7.916: 0.525
      8.0: 0.55
      12.0: 0.25
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      2.0: 20
      3.0: 20
      4.0: 20
      5.066: 40
      6.0: 20
      6.333: 40
      7.916: 40
      8.0: 20
      12.0: 20
  S17:
    instruction: pick up the chocolate pudding
    level: 2.0
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.95
      1.2: 0.95
      1.5: 0.867
      1.875: 0.825
      2.0: 0.8
      3.0: 0.45
      4.0: 0.35
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.2: 40
      1.5: 60
      1.875: 40
      2.0: 20
      3.0: 20
      4.0: 20
  S18:
    instruction: put the chocolate pudding to the right of the plate
    level: 5.04
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 1.0
      2.0: 1.0
      3.0: 0.9
      3.84: 0.925
      4.0: 0.9
      4.8: 0.825
      6.0: 0.7
      8.0: 0.45
      12.0: 0.15
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      2.0: 20
      3.0: 20
      3.84: 40
      4.0: 20
      4.8: 40
      6.0: 60
      8.0: 20
      12.0: 20
  S19:
    instruction: pick up the white mug
    level: 2.167
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.9
      1.8: 0.85
      2.0: 0.85
      2.25: 0.775
      2.812: 0.65
      3.0: 0.65
      4.0: 0.3
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      1.8: 40
      2.0: 20
      2.25: 40
      2.812: 40
      3.0: 20
      4.0: 20
  S20:
    instruction: put the white mug on the left plate
    level: 2.799
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.85
      1.866: 1.0
      2.0: 0.85
      2.333: 0.925
      2.916: 0.775
      3.0: 0.7
      4.0: 0.55
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      1.866: 40
      2.0: 20
      2.333: 40
      2.916: 40
      3.0: 20
      4.0: 20
  S21:
    instruction: pick up the yellow and white mug
    level: 2.235
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 0.95
      1.5: 0.95
      1.6: 0.9
      2.0: 0.867
      2.5: 0.725
      3.0: 0.65
      4.0: 0.4
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      1.6: 40
      2.0: 60
      2.5: 40
      3.0: 20
      4.0: 20
  S22:
    instruction: put the yellow and white mug on the right plate
    level: 2.8
    measured:
      0.0: 1.0
      0.25: 1.0
      0.5: 1.0
      1.0: 1.0
      1.5: 0.9
      2.0: 0.95
      2.5: 0.875
      3.0: 0.7
      3.125: 0.775
      4.0: 0.5
    trials:
      0.0: 20
      0.25: 20
      0.5: 20
      1.0: 20
      1.5: 20
      2.0: 60
      2.5: 40
      3.0: 20
      3.125: 40
      4.0: 20
