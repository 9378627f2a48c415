# Noise profile: each skill's level fitted to 80% atomic success. Written by
# `bench_skills.py --fit` from sweeps by `bench_skills.py --levels ... --json`; its
# defaults (the levels of unlisted instructions) by `bench_skills.py --fit-defaults`.
target: 0.8
default: 1.957
trials: 20
command: benchmarks/bench_skills.py --trials 20 --levels 0 --jobs 2 --json runs/calib/sweep0.json;
  benchmarks/bench_skills.py --trials 20 --levels 0.25,0.5,1,1.5,2,3,4 --jobs 2 --json
  runs/calib/sweep.json; benchmarks/bench_skills.py --trials 20 --levels 6,8,12 --skills
  S2,S4,S6,S10,S11,S16,S18 --jobs 2 --json runs/calib/sweep_high.json; benchmarks/bench_skills.py
  --around noisy-80 --factors 0.8,1,1.25 --trials 40 --seed 2000 --jobs 2 --json runs/calib/sweep_fine.json;
  benchmarks/bench_skills.py --around noisy-80 --factors 0.3,0.5,0.75,1 --skills S2,S4,S6,S8,S9,S10,S13,S16,S18,S20,S22
  --trials 30 --seed 3000 --setup-policy embedded:noisy-80 --setup-tries 5 --jobs
  2 --json runs/calib/sweep_place.json; benchmarks/bench_skills.py --fit runs/calib/sweep0.json
  runs/calib/sweep.json runs/calib/sweep_high.json runs/calib/sweep_fine.json runs/calib/sweep_place.json
  --target 0.8 --setup-policy embedded:noisy-80 --write runtime/interaction/noise_profiles/noisy-80.yaml;
  benchmarks/bench_skills.py --trials 40 --levels 0,0.4,0.6,0.8,1.0,1.2 --skills S12
  --seed 4000 --jobs 2 --json runs/calib/sweep_moka_guard.json; benchmarks/bench_skills.py
  --trials 60 --levels 0.3,0.45,0.55,0.7 --skills S12 --seed 5000 --jobs 2 --json
  runs/calib/sweep_moka_guard_fine.json; benchmarks/bench_skills.py --fit runs/calib/sweep_moka_guard.json
  runs/calib/sweep_moka_guard_fine.json --target 0.8 --setup-policy embedded:noisy-80
  --update runtime/interaction/noise_profiles/noisy-80.yaml --write runtime/interaction/noise_profiles/noisy-80.yaml;
  benchmarks/bench_skills.py --around noisy-80 --factors 0.6,0.8,1,1.25,1.6 --skills
  S13 --trials 40 --seed 6000 --setup-policy embedded:noisy-80 --setup-tries 5 --jobs
  2 --json runs/calib/sweep_moka_place.json; benchmarks/bench_skills.py --levels 1.5,2,3,4
  --skills S13 --trials 40 --seed 6000 --setup-policy embedded:noisy-80 --setup-tries
  5 --jobs 2 --json runs/calib/sweep_moka_place_high.json; benchmarks/bench_skills.py
  --fit runs/calib/sweep_moka_place.json runs/calib/sweep_moka_place_high.json --target
  0.8 --setup-policy embedded:noisy-80 --update runtime/interaction/noise_profiles/noisy-80.yaml
  --write runtime/interaction/noise_profiles/noisy-80.yaml; benchmarks/bench_skills.py
  --trials 40 --levels 0,0.2,0.3,0.4,0.5,0.6 --skills S1,S5 --seed 4000 --jobs 2 --json
  runs/calib/sweep_cans_guard.json; benchmarks/bench_skills.py --trials 60 --levels
  0.35,0.45 --skills S1,S5 --seed 5000 --jobs 2 --json runs/calib/sweep_cans_guard_fine.json;
  benchmarks/bench_skills.py --fit runs/calib/sweep_cans_guard.json runs/calib/sweep_cans_guard_fine.json
  --target 0.8 --setup-policy embedded:noisy-80 --update runtime/interaction/noise_profiles/noisy-80.yaml
  --write runtime/interaction/noise_profiles/noisy-80.yaml; benchmarks/bench_skills.py
  --around noisy-80 --factors 0.7,1,1.4 --skills S2,S6 --trials 40 --seed 6000 --setup-policy
  embedded:noisy-80 --setup-tries 5 --jobs 2 --json runs/calib/sweep_cans_place.json;
  benchmarks/bench_skills.py --fit runs/calib/sweep_cans_place.json --target 0.8 --setup-policy
  embedded:noisy-80 --update runtime/interaction/noise_profiles/noisy-80.yaml --write
  runtime/interaction/noise_profiles/noisy-80.yaml; benchmarks/bench_skills.py --around
  noisy-80 --factors 0.7,1,1.4 --skills S7,S8,S9,S10 --trials 40 --seed 6000 --setup-policy
  embedded:noisy-80 --setup-tries 5 --jobs 2 --json runs/calib/sweep_bowls_anchor.json;
  benchmarks/bench_skills.py --fit runs/calib/sweep_bowls_anchor.json --target 0.8
  --setup-policy embedded:noisy-80 --update runtime/interaction/noise_profiles/noisy-80.yaml
  --write runtime/interaction/noise_profiles/noisy-80.yaml; benchmarks/bench_skills.py
  --trials 40 --levels 0.6,0.9,1.2,1.6,2.0 --skills S19,S21 --seed 4000 --jobs 2 --json
  runs/calib/sweep_mugs_guard.json; benchmarks/bench_skills.py --fit runs/calib/sweep_mugs_guard.json
  --target 0.8 --setup-policy embedded:noisy-80 --update runtime/interaction/noise_profiles/noisy-80.yaml
  --write runtime/interaction/noise_profiles/noisy-80.yaml; benchmarks/bench_skills.py
  --around noisy-80 --factors 0.7,1,1.4 --skills S20,S22 --trials 40 --seed 6000 --setup-policy
  embedded:noisy-80 --setup-tries 5 --jobs 2 --json runs/calib/sweep_mugs_place.json;
  benchmarks/bench_skills.py --levels 1.6,2.2,3.0 --skills S20,S22 --trials 40 --seed
  6000 --setup-policy embedded:noisy-80 --setup-tries 5 --jobs 2 --json runs/calib/sweep_mugs_place_high.json;
  benchmarks/bench_skills.py --fit runs/calib/sweep_mugs_place.json runs/calib/sweep_mugs_place_high.json
  --target 0.8 --setup-policy embedded:noisy-80 --update runtime/interaction/noise_profiles/noisy-80.yaml
  --write runtime/interaction/noise_profiles/noisy-80.yaml; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills open --per-skill 1 --sample-seed 7601 --starts canonical
  --trials 15 --jobs 1 --seed 7601 --policy embedded:1.0 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_open_1.0.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills open --per-skill 1 --sample-seed 7601 --starts canonical
  --trials 15 --jobs 1 --seed 7601 --policy embedded:2.0 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_open_2.0.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills open --per-skill 1 --sample-seed 7601 --starts canonical
  --trials 15 --jobs 1 --seed 7601 --policy embedded:3.0 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_open_3.0.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills pick --per-skill 6 --sample-seed 7601 --starts canonical
  --trials 3 --jobs 1 --seed 7601 --policy embedded:0.8 --json runs/calib/defaults_pick_0.8.json;
  benchmarks/bench_coverage.py --unlisted noisy-80 --skills pick --per-skill 6 --sample-seed
  7601 --starts canonical --trials 3 --jobs 1 --seed 7601 --policy embedded:1.4 --json
  runs/calib/defaults_pick_1.4.json; benchmarks/bench_coverage.py --unlisted noisy-80
  --skills pick --per-skill 6 --sample-seed 7601 --starts canonical --trials 3 --jobs
  1 --seed 7601 --policy embedded:1.7 --setup-policy embedded:noisy-80 --setup-tries
  5 --json runs/calib/defaults_pick_1.7.json; benchmarks/bench_coverage.py --unlisted
  noisy-80 --skills pick --per-skill 6 --sample-seed 7601 --starts canonical --trials
  3 --jobs 1 --seed 7601 --policy embedded:2.0 --json runs/calib/defaults_pick_2.0.json;
  benchmarks/bench_coverage.py --unlisted noisy-80 --skills pick --per-skill 6 --sample-seed
  7601 --starts canonical --trials 3 --jobs 1 --seed 7601 --policy embedded:2.6 --setup-policy
  embedded:noisy-80 --setup-tries 5 --json runs/calib/defaults_pick_2.6.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills place --per-skill 18 --sample-seed 7601 --starts canonical
  --trials 1 --jobs 1 --seed 7601 --policy embedded:0 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_place_0.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills place --per-skill 18 --sample-seed 7601 --starts canonical
  --trials 1 --jobs 1 --seed 7601 --policy embedded:0.6 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_place_0.6.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills place --per-skill 18 --sample-seed 7601 --starts canonical
  --trials 1 --jobs 1 --seed 7601 --policy embedded:1.2 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_place_1.2.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills place --per-skill 18 --sample-seed 7602 --starts canonical
  --trials 1 --jobs 1 --seed 7602 --policy embedded:1.2 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_place_1.2_s7602.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills place --per-skill 18 --sample-seed 7601 --starts canonical
  --trials 1 --jobs 1 --seed 7601 --policy embedded:2.0 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_place_2.0.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills place --per-skill 18 --sample-seed 7602 --starts canonical
  --trials 1 --jobs 1 --seed 7602 --policy embedded:2.0 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_place_2.0_s7602.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills place --per-skill 18 --sample-seed 7601 --starts canonical
  --trials 1 --jobs 1 --seed 7601 --policy embedded:3.2 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_place_3.2.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills place --per-skill 18 --sample-seed 7602 --starts canonical
  --trials 1 --jobs 1 --seed 7602 --policy embedded:3.2 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_place_3.2_s7602.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills stack --per-skill 18 --sample-seed 7601 --starts canonical
  --trials 1 --jobs 1 --seed 7601 --policy embedded:0.5 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_stack_0.5.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills stack --per-skill 18 --sample-seed 7601 --starts canonical
  --trials 1 --jobs 1 --seed 7601 --policy embedded:1.0 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_stack_1.0.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills stack --per-skill 18 --sample-seed 7602 --starts canonical
  --trials 1 --jobs 1 --seed 7602 --policy embedded:1.0 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_stack_1.0_s7602.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills stack --per-skill 18 --sample-seed 7601 --starts canonical
  --trials 1 --jobs 1 --seed 7601 --policy embedded:2.0 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_stack_2.0.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills stack --per-skill 18 --sample-seed 7602 --starts canonical
  --trials 1 --jobs 1 --seed 7602 --policy embedded:2.0 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_stack_2.0_s7602.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills stack --per-skill 18 --sample-seed 7601 --starts canonical
  --trials 1 --jobs 1 --seed 7601 --policy embedded:3.2 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_stack_3.2.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills stack --per-skill 18 --sample-seed 7602 --starts canonical
  --trials 1 --jobs 1 --seed 7602 --policy embedded:3.2 --setup-policy embedded:noisy-80
  --setup-tries 5 --json runs/calib/defaults_stack_3.2_s7602.json; benchmarks/bench_coverage.py
  --unlisted noisy-80 --skills turn_off --per-skill 1 --sample-seed 7601 --starts
  canonical --trials 15 --jobs 1 --seed 7601 --policy embedded:0.6 --setup-policy
  embedded:noisy-80 --setup-tries 5 --json runs/calib/defaults_turn_off_0.6.json;
  benchmarks/bench_coverage.py --unlisted noisy-80 --skills turn_off --per-skill 1
  --sample-seed 7601 --starts canonical --trials 15 --jobs 1 --seed 7601 --policy
  embedded:1.0 --setup-policy embedded:noisy-80 --setup-tries 5 --json runs/calib/defaults_turn_off_1.0.json;
  benchmarks/bench_coverage.py --unlisted noisy-80 --skills turn_off --per-skill 1
  --sample-seed 7601 --starts canonical --trials 15 --jobs 1 --seed 7601 --policy
  embedded:1.6 --setup-policy embedded:noisy-80 --setup-tries 5 --json runs/calib/defaults_turn_off_1.6.json;
  benchmarks/bench_skills.py --fit-defaults runs/calib/defaults_open_1.0.json runs/calib/defaults_open_2.0.json
  runs/calib/defaults_open_3.0.json runs/calib/defaults_pick_0.8.json runs/calib/defaults_pick_1.4.json
  runs/calib/defaults_pick_1.7.json runs/calib/defaults_pick_2.0.json runs/calib/defaults_pick_2.6.json
  runs/calib/defaults_place_0.json runs/calib/defaults_place_0.6.json runs/calib/defaults_place_1.2.json
  runs/calib/defaults_place_1.2_s7602.json runs/calib/defaults_place_2.0.json runs/calib/defaults_place_2.0_s7602.json
  runs/calib/defaults_place_3.2.json runs/calib/defaults_place_3.2_s7602.json runs/calib/defaults_stack_0.5.json
  runs/calib/defaults_stack_1.0.json runs/calib/defaults_stack_1.0_s7602.json runs/calib/defaults_stack_2.0.json
  runs/calib/defaults_stack_2.0_s7602.json runs/calib/defaults_stack_3.2.json runs/calib/defaults_stack_3.2_s7602.json
  runs/calib/defaults_turn_off_0.6.json runs/calib/defaults_turn_off_1.0.json runs/calib/defaults_turn_off_1.6.json
  --target 0.8 --setup-policy embedded:noisy-80 --update runtime/interaction/noise_profiles/noisy-80.yaml
  --write runtime/interaction/noise_profiles/noisy-80.yaml; benchmarks/bench_skills.py
  --around noisy-80 --factors 1,2,3 --skills S1,S5 --trials 40 --seed 7000 --jobs
  1 --json runs/calib/sweep_cans_repick.json; benchmarks/bench_skills.py --fit
  runs/calib/sweep_cans_repick.json --target 0.8 --setup-policy embedded:noisy-80
  --update runtime/interaction/noise_profiles/noisy-80.yaml --write runtime/interaction/noise_profiles/noisy-80.yaml
skills:
  S1:
    instruction: pick up the alphabet soup
    level: 1.206
    measured:
      0.464: 0.975
      0.928: 0.95
      1.392: 0.7
    trials:
      0.464: 40
      0.928: 40
      1.392: 40
  S2:
    instruction: put the alphabet soup in the basket
    level: 2.112
    measured:
      1.617: 0.925
      2.31: 0.75
      3.234: 0.675
    trials:
      1.617: 40
      2.31: 40
      3.234: 40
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
    level: 5.417
    measured:
      1.857: 1.0
      3.095: 1.0
      4.643: 0.9
      6.191: 0.7
    trials:
      1.857: 30
      3.095: 30
      4.643: 30
      6.191: 30
  S5:
    instruction: pick up the tomato sauce
    level: 1.183
    measured:
      0.487: 1.0
      0.974: 0.875
      1.461: 0.7
    trials:
      0.487: 40
      0.974: 40
      1.461: 40
  S6:
    instruction: put the tomato sauce in the basket
    level: 1.812
    measured:
      1.547: 0.875
      2.21: 0.675
      3.094: 0.7
    trials:
      1.547: 40
      2.21: 40
      3.094: 40
  S7:
    instruction: pick up the black bowl
    level: 2.405
    measured:
      1.932: 0.9
      2.76: 0.725
      3.864: 0.375
    trials:
      1.932: 40
      2.76: 40
      3.864: 40
  S8:
    instruction: put the black bowl on the plate
    level: 1.965
    measured:
      1.429: 0.975
      2.042: 0.775
      2.859: 0.55
    trials:
      1.429: 40
      2.042: 40
      2.859: 40
  S9:
    instruction: stack the black bowl on the black bowl
    level: 0.886
    measured:
      0.756: 0.85
      1.08: 0.725
      1.512: 0.525
    trials:
      0.756: 40
      1.08: 40
      1.512: 40
  S10:
    instruction: put the black bowl in the bottom drawer
    level: 3.15
    measured:
      3.15: 0.8
      4.5: 0.7
      6.3: 0.725
    trials:
      3.15: 40
      4.5: 40
      6.3: 40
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
    level: 0.55
    measured:
      0.0: 1.0
      0.3: 0.983
      0.4: 0.9
      0.45: 0.867
      0.55: 0.8
      0.6: 0.75
      0.7: 0.75
      0.8: 0.6
      1.0: 0.6
      1.2: 0.625
    trials:
      0.0: 40
      0.3: 60
      0.4: 40
      0.45: 60
      0.55: 60
      0.6: 40
      0.7: 60
      0.8: 40
      1.0: 40
      1.2: 40
  S13:
    instruction: put the moka pot on the stove
    level: 1.833
    measured:
      0.3816: 0.975
      0.5088: 0.975
      0.636: 0.975
      0.795: 0.975
      1.018: 0.975
      1.5: 0.95
      2.0: 0.725
      3.0: 0.375
      4.0: 0.125
    trials:
      0.3816: 40
      0.5088: 40
      0.636: 40
      0.795: 40
      1.018: 40
      1.5: 40
      2.0: 40
      3.0: 40
      4.0: 40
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
      1.867: 1.0
      3.111: 1.0
      4.667: 0.933
      6.222: 0.8
    trials:
      1.867: 30
      3.111: 30
      4.667: 30
      6.222: 30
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
      1.512: 0.967
      2.52: 1.0
      3.78: 0.967
      5.04: 0.867
    trials:
      1.512: 30
      2.52: 30
      3.78: 30
      5.04: 30
  S19:
    instruction: pick up the white mug
    level: 1.6
    measured:
      0.6: 0.975
      0.9: 0.925
      1.2: 0.875
      1.6: 0.8
      2.0: 0.65
    trials:
      0.6: 40
      0.9: 40
      1.2: 40
      1.6: 40
      2.0: 40
  S20:
    instruction: put the white mug on the left plate
    level: 2.05
    measured:
      0.588: 1.0
      0.84: 0.95
      1.176: 0.95
      1.6: 0.95
      2.2: 0.75
      3.0: 0.65
    trials:
      0.588: 40
      0.84: 40
      1.176: 40
      1.6: 40
      2.2: 40
      3.0: 40
  S21:
    instruction: pick up the yellow and white mug
    level: 1.95
    measured:
      0.6: 1.0
      0.9: 0.975
      1.2: 0.975
      1.6: 0.975
      2.0: 0.775
    trials:
      0.6: 40
      0.9: 40
      1.2: 40
      1.6: 40
      2.0: 40
  S22:
    instruction: put the yellow and white mug on the right plate
    level: 1.317
    measured:
      0.588: 0.85
      0.84: 0.9
      1.176: 0.85
      1.6: 0.7
      2.2: 0.7
      3.0: 0.525
    trials:
      0.588: 40
      0.84: 40
      1.176: 40
      1.6: 40
      2.2: 40
      3.0: 40
defaults:
  pick:
    template: pick up the {obj}
    level: 1.623
    cells:
    - pick cream_cheese
    - pick ketchup
    - pick milk
    - pick orange_juice
    - pick red_mug
    - pick yellow_white_mug
    measured:
      0.8: 1.0
      1.4: 0.944
      1.7: 0.722
      2.0: 0.778
      2.6: 0.556
    trials:
      0.8: 18
      1.4: 18
      1.7: 18
      2.0: 18
      2.6: 18
    from_skills: []
  place:
    template: put the {obj} {relation} the {target}
    level: 2.034
    cells:
    - place alphabet_soup → black_bowl (left_of)
    - place alphabet_soup → black_bowl (right_of)
    - place black_bowl → basket (in)
    - place black_bowl → stove (on)
    - place butter → stove (on)
    - place chocolate_pudding → black_bowl (on)
    - place chocolate_pudding → plate (on)
    - place cream_cheese → plate (on)
    - place cream_cheese → stove (left_of)
    - place cream_cheese → stove (right_of)
    - place ketchup → basket (right_of)
    - place ketchup → black_bowl (right_of)
    - place milk → plate (left_of)
    - place milk → plate (on)
    - place moka_pot → basket (in)
    - place moka_pot → basket (left_of)
    - place moka_pot → basket (right_of)
    - place moka_pot → black_bowl (on)
    - place moka_pot → drawer (left_of)
    - place moka_pot → stove (right_of)
    - place orange_juice → black_bowl (on)
    - place orange_juice → plate (on)
    - place orange_juice → stove (left_of)
    - place red_mug → black_bowl (right_of)
    - place red_mug → plate (right_of)
    - place tomato_sauce → black_bowl (left_of)
    - place white_mug → basket (in)
    - place white_mug → black_bowl (on)
    - place white_mug → drawer (left_of)
    - place yellow_white_mug → basket (left_of)
    - place yellow_white_mug → black_bowl (on)
    - place yellow_white_mug → plate (left_of)
    measured:
      0.0: 0.833
      0.6: 0.833
      1.2: 0.861
      2.0: 0.806
      3.2: 0.611
    trials:
      0.0: 18
      0.6: 18
      1.2: 36
      2.0: 36
      3.2: 36
    from_skills: []
  stack:
    template: stack the {obj} on the {target}
    level: 2.206
    cells:
    - stack alphabet_soup → black_bowl
    - stack alphabet_soup → plate
    - stack black_bowl → stove
    - stack butter → black_bowl
    - stack butter → stove
    - stack chocolate_pudding → black_bowl
    - stack chocolate_pudding → stove
    - stack cream_cheese → black_bowl
    - stack cream_cheese → plate
    - stack cream_cheese → stove
    - stack ketchup → black_bowl
    - stack ketchup → plate
    - stack ketchup → stove
    - stack milk → black_bowl
    - stack milk → plate
    - stack moka_pot → stove
    - stack orange_juice → black_bowl
    - stack orange_juice → plate
    - stack red_mug → black_bowl
    - stack red_mug → plate
    - stack tomato_sauce → black_bowl
    - stack tomato_sauce → plate
    - stack tomato_sauce → stove
    - stack white_mug → black_bowl
    - stack white_mug → plate
    - stack white_mug → stove
    - stack yellow_white_mug → black_bowl
    - stack yellow_white_mug → plate
    - stack yellow_white_mug → stove
    measured:
      0.5: 0.944
      1.0: 0.889
      2.0: 0.833
      3.2: 0.639
    trials:
      0.5: 18
      1.0: 36
      2.0: 36
      3.2: 36
    from_skills: []
  turn_on:
    template: turn on the {obj}
    level: 1.048
    cells: []
    measured: {}
    trials: {}
    from_skills:
    - S14
  turn_off:
    template: turn off the {obj}
    level: 1.4
    cells:
    - turn_off stove
    measured:
      0.6: 1.0
      1.0: 0.933
      1.6: 0.733
    trials:
      0.6: 15
      1.0: 15
      1.6: 15
    from_skills: []
  open:
    template: open the {obj}
    level: 1.5
    cells:
    - open drawer
    measured:
      1.0: 0.933
      2.0: 0.667
      3.0: 0.267
    trials:
      1.0: 15
      2.0: 15
      3.0: 15
    from_skills: []
  close:
    template: close the {obj}
    level: 1.594
    cells: []
    measured: {}
    trials: {}
    from_skills:
    - S11
