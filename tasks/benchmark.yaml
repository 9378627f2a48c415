# The benchmark of LiLo-VLA (BENCHMARK.md): the 21 simulation tasks, their suites and orders.
# `lilo bench` reads this to lay out the paper's Table 1.
suites:
  long_plus:
    title: LIBERO-Long++
    columns: [original, variant]
  ultra_long:
    title: Ultra-Long
    columns: [original, variant_1, variant_2]
tasks:
  T1: {file: stove_moka.lilo, suite: long_plus, column: original}
  T2: {file: stove_moka_variant.lilo, suite: long_plus, column: variant}
  T3: {file: soup_cheese.lilo, suite: long_plus, column: original}
  T4: {file: soup_cheese_variant.lilo, suite: long_plus, column: variant}
  T5: {file: soup_tomato.lilo, suite: long_plus, column: original}
  T6: {file: soup_tomato_variant.lilo, suite: long_plus, column: variant}
  T7: {file: cheese_butter.lilo, suite: long_plus, column: original}
  T8: {file: cheese_butter_variant.lilo, suite: long_plus, column: variant}
  T9: {file: two_mugs.lilo, suite: long_plus, column: original}
  T10: {file: two_mugs_variant.lilo, suite: long_plus, column: variant}
  T11: {file: mug_pudding.lilo, suite: long_plus, column: original}
  T12: {file: mug_pudding_variant.lilo, suite: long_plus, column: variant}
  T13: {file: kitchen_org.lilo, suite: ultra_long, column: original}
  T14: {file: kitchen_org_v1.lilo, suite: ultra_long, column: variant_1}
  T15: {file: kitchen_org_v2.lilo, suite: ultra_long, column: variant_2}
  T16: {file: cooking_prep.lilo, suite: ultra_long, column: original}
  T17: {file: cooking_prep_v1.lilo, suite: ultra_long, column: variant_1}
  T18: {file: cooking_prep_v2.lilo, suite: ultra_long, column: variant_2}
  T19: {file: table_org.lilo, suite: ultra_long, column: original}
  T20: {file: table_org_v1.lilo, suite: ultra_long, column: variant_1}
  T21: {file: table_org_v2.lilo, suite: ultra_long, column: variant_2}
