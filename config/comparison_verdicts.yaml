# The comparison check's verdicts per stiffness divisor (docs/model.md, "The reduction
# check"): a comparison is kept at a divisor when its difference there has the sign and,
# within a factor 2, the size of the difference at the study's reduction (D = 1000),
# wherever that is decided (beyond twice its spread over packing seeds).
# Written by `python -m cathode_dem.invariance.record <check json>`; do not edit by hand.
cohesion:
  command: snakemake --cores 2 results/invariance/full/check_cohesion.json
  date: 2026-12-25 14:00 UTC
  difference: high minus low (cohesion)
  divisors:
    '10000':
      am_am_rdf_peak:
        difference: -0.046680195630110166
        reason: sign differs from the study's
        spread: 0.1589624679974002
        study_difference: 0.34991516510758425
        study_spread: 0.16991488593111456
        verdict: not kept
      bc_bc_coordination:
        difference: 0.5003446182143367
        reason: same sign, within a factor 2
        spread: 0.041362839882985954
        study_difference: 0.675268217146729
        study_spread: 0.05428059844794875
        verdict: kept
      effective_diffusivity:
        difference: 0.1462712352661773
        reason: sign differs from the study's
        spread: 0.015431598347148525
        study_difference: -0.12985326151969867
        study_spread: 0.026591105338310175
        verdict: not kept
      electrical_conductivity:
        difference: 0.01461592893001459
        reason: same sign, within a factor 2
        spread: 0.004013170158138556
        study_difference: 0.022215692689523153
        study_spread: 0.0032969862084372597
        verdict: kept
      porosity:
        difference: 0.11121625789899037
        reason: sign differs from the study's
        spread: 0.013675746441320403
        study_difference: -0.10252016438706568
        study_spread: 0.02285467074970802
        verdict: not kept
      solid_percolating_fraction:
        difference: -0.01756297196284018
        reason: study-reduction difference within 2 spreads of zero
        spread: 0.009409820754670844
        study_difference: 9.790719533331327e-06
        study_spread: 0.00047843988318683583
        verdict: undecided
      tortuosity_factor:
        difference: -0.23578854981730468
        reason: sign differs from the study's
        spread: 0.027851282906797836
        study_difference: 0.22918404846977758
        study_spread: 0.032029550451554555
        verdict: not kept
    '100000':
      am_am_rdf_peak:
        difference: 0.10759907052483397
        reason: less than 1/2 of the study's
        spread: 0.22697049847386083
        study_difference: 0.34991516510758425
        study_spread: 0.16991488593111456
        verdict: not kept
      bc_bc_coordination:
        difference: 0.4134729969416968
        reason: same sign, within a factor 2
        spread: 0.037249813614791225
        study_difference: 0.675268217146729
        study_spread: 0.05428059844794875
        verdict: kept
      effective_diffusivity:
        difference: 0.06269653407342657
        reason: sign differs from the study's
        spread: 0.004197632846066546
        study_difference: -0.12985326151969867
        study_spread: 0.026591105338310175
        verdict: not kept
      electrical_conductivity:
        difference: 0.02106896588589227
        reason: same sign, within a factor 2
        spread: 0.0036075543169326032
        study_difference: 0.022215692689523153
        study_spread: 0.0032969862084372597
        verdict: kept
      porosity:
        difference: 0.057624472600312004
        reason: sign differs from the study's
        spread: 0.0030603290156216247
        study_difference: -0.10252016438706568
        study_spread: 0.02285467074970802
        verdict: not kept
      solid_percolating_fraction:
        difference: 0.00012401013903684532
        reason: study-reduction difference within 2 spreads of zero
        spread: 0.0003190116956827541
        study_difference: 9.790719533331327e-06
        study_spread: 0.00047843988318683583
        verdict: undecided
      tortuosity_factor:
        difference: -0.1264755481360964
        reason: sign differs from the study's
        spread: 0.008552592635040861
        study_difference: 0.22918404846977758
        study_spread: 0.032029550451554555
        verdict: not kept
    1e+06:
      am_am_rdf_peak:
        difference: -0.39277219720031153
        reason: sign differs from the study's
        spread: 0.13591281408215314
        study_difference: 0.34991516510758425
        study_spread: 0.16991488593111456
        verdict: not kept
      bc_bc_coordination:
        difference: 0.2451036126196895
        reason: less than 1/2 of the study's
        spread: 0.06338827556445191
        study_difference: 0.675268217146729
        study_spread: 0.05428059844794875
        verdict: not kept
      effective_diffusivity:
        difference: 0.030647202949038554
        reason: sign differs from the study's
        spread: 0.004029344012674736
        study_difference: -0.12985326151969867
        study_spread: 0.026591105338310175
        verdict: not kept
      electrical_conductivity:
        difference: 0.0177687788630191
        reason: same sign, within a factor 2
        spread: 0.003630476711659967
        study_difference: 0.022215692689523153
        study_spread: 0.0032969862084372597
        verdict: kept
      porosity:
        difference: 0.039337363450477225
        reason: sign differs from the study's
        spread: 0.00263878058002796
        study_difference: -0.10252016438706568
        study_spread: 0.02285467074970802
        verdict: not kept
      solid_percolating_fraction:
        difference: 0.00031218512226294237
        reason: study-reduction difference within 2 spreads of zero
        spread: 0.00016289483865570797
        study_difference: 9.790719533331327e-06
        study_spread: 0.00047843988318683583
        verdict: undecided
      tortuosity_factor:
        difference: -0.06141178303005024
        reason: sign differs from the study's
        spread: 0.014972808951714017
        study_difference: 0.22918404846977758
        study_spread: 0.032029550451554555
        verdict: not kept
    '30000':
      am_am_rdf_peak:
        difference: 0.2045873280417223
        reason: same sign, within a factor 2
        spread: 0.2912182260950758
        study_difference: 0.34991516510758425
        study_spread: 0.16991488593111456
        verdict: kept
      bc_bc_coordination:
        difference: 0.42514606165464075
        reason: same sign, within a factor 2
        spread: 0.047405581113673524
        study_difference: 0.675268217146729
        study_spread: 0.05428059844794875
        verdict: kept
      effective_diffusivity:
        difference: 0.09725010240485643
        reason: sign differs from the study's
        spread: 0.008010691470396066
        study_difference: -0.12985326151969867
        study_spread: 0.026591105338310175
        verdict: not kept
      electrical_conductivity:
        difference: 0.015348616479793718
        reason: same sign, within a factor 2
        spread: 0.002756472854257273
        study_difference: 0.022215692689523153
        study_spread: 0.0032969862084372597
        verdict: kept
      porosity:
        difference: 0.07930932952777481
        reason: sign differs from the study's
        spread: 0.004629546588302765
        study_difference: -0.10252016438706568
        study_spread: 0.02285467074970802
        verdict: not kept
      solid_percolating_fraction:
        difference: 0.001477106809545048
        reason: study-reduction difference within 2 spreads of zero
        spread: 0.0002842295941675025
        study_difference: 9.790719533331327e-06
        study_spread: 0.00047843988318683583
        verdict: undecided
      tortuosity_factor:
        difference: -0.17466353327171436
        reason: sign differs from the study's
        spread: 0.012816447887541993
        study_difference: 0.22918404846977758
        study_spread: 0.032029550451554555
        verdict: not kept
  largest_kept_divisor:
    am_am_rdf_peak: 30000.0
    bc_bc_coordination: 100000.0
    effective_diffusivity: null
    electrical_conductivity: 1000000.0
    porosity: null
    solid_percolating_fraction: null
    tortuosity_factor: null
  machine:
    cores: 2
    cpu: AMD EPYC
    load_average:
    - 1.0244140625
    - 1.36328125
    - 1.72607421875
    memory_gib: 23.5
    os: Linux-7.3.0-fc-v793-x86_64-with-glibc2.36
    python: 3.11.7
  seeds:
  - 0
  - 1
  - 2
