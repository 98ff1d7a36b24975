# endoswarm plan a7aaa0fb93e391c8 (70 runs) as a Kubernetes Indexed Job of 70 runs, written by `endoswarm plan --k8s-job`.
# Results go to /results/a7aaa0fb93e391c8 on the volume endoswarm-results; the plan is the ConfigMap endoswarm-plan-a7aaa0fb93e391c8 (mounted at /plan).
# docs/cluster.md ("Kubernetes") walks through applying it and collecting.
---
{
  "apiVersion": "v1",
  "data": {
    "plan.json": "{\"checkpoints_s\":[300.0,1200.0],\"duration_s\":1200.0,\"format\":\"endoswarm-plan\",\"id\":\"a7aaa0fb93e391c8\",\"name\":\"experiment\",\"params\":{\"approach\":{\"slow_m\":0.5,\"speed_fraction\":0.5,\"stop_sonar_m\":0.15,\"turn_gain\":0.6,\"yield_m\":1.0},\"faps\":{\"drop\":{\"act_bearing_rad\":0.35,\"act_m\":0.35,\"refractory_s\":8.0,\"success_probability\":0.95,\"timeout_s\":15.0,\"trigger_m\":1.0,\"turn_after_s\":2.6},\"pickup\":{\"act_bearing_rad\":0.35,\"act_m\":0.35,\"refractory_s\":8.0,\"success_probability\":0.9,\"timeout_s\":15.0,\"trigger_m\":0.8},\"recharge\":{\"act_bearing_rad\":0.35,\"act_m\":0.5,\"below_fraction\":0.5,\"full_fraction\":0.95,\"refractory_s\":8.0,\"success_probability\":0.95,\"timeout_s\":15.0,\"trigger_m\":1.5}},\"glands\":[{\"activation\":{\"function\":\"sonar_proximity\",\"range_m\":1.5},\"alpha\":1.2,\"beta\":0.8,\"name\":\"obstacle\",\"stimulation\":\"eq6\"},{\"activation\":{\"function\":\"robot_proximity\",\"range_m\":1.5},\"alpha\":3.0,\"beta\":0.5,\"name\":\"crowding\",\"stimulation\":\"eq6\"},{\"activation\":{\"baseline\":0.3,\"beacon\":0.7,\"function\":\"sociability\"},\"alpha\":0.2,\"beta\":0.9,\"name\":\"sociability\",\"stimulation\":\"eq6\"},{\"activation\":{\"baseline\":0.5,\"function\":\"hunger\",\"ramp_s\":60.0},\"alpha\":0.4,\"beta\":0.8,\"name\":\"hunger\",\"stimulation\":\"eq6\"},{\"activation\":{\"below_fraction\":0.5,\"function\":\"energy\"},\"alpha\":0.4,\"beta\":0.8,\"name\":\"energy\",\"stimulation\":\"eq6\"},{\"activation\":{\"beacon\":0.6,\"function\":\"delivery\"},\"alpha\":0.4,\"beta\":0.8,\"name\":\"delivery\",\"stimulation\":\"eq6\"}],\"provenance\":{\"note\":\"Hand-tuned in sessions 1-9 against the findings of issue 7, compared on study seeds 1-16 and judged on 17-32 (docs/model.md, calibration status); seeds 11-20 also gave the traces behind the tuning. Judge this file on other seeds.\",\"tuned_on_study_seeds\":[1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23,24,25,26,27,28,29,30,31,32]},\"taxes\":{\"cohesion\":{\"network\":{\"hidden\":6,\"hidden_weights\":[[1.8825061571251922,0.3941199953441169,1.1307724806125656,-1.6812150711839564],[1.0271253626142063,-1.459115212487724,1.3722798971997496,0.04961905382412172],[-0.07305456256361376,-0.9468822248424971,0.1263055460127337,-1.0093560554466052],[-0.13100102240343275,1.5628279320191334,0.22891111316391097,-0.9522007629419752],[1.6747427116505595,-2.034995270793093,1.2123480239179931,-0.2437428419622978],[0.29285170729073434,1.2406605791781498,-0.19742513815232698,-0.4470440342257105]],\"inputs\":3,\"output_weights\":[[-0.10047771805511216,0.16698588314633842,-1.068522597425299,-0.6023586380862346,0.7100621520570942,1.0806372908764637,-1.4205992787102344],[-0.5447130354158206,0.3552289066578908,1.3281913685379385,-0.1869766461431088,-1.2482376934460844,-1.163904418786942,1.4263597441075577]],\"outputs\":2},\"range_m\":3.0,\"sensitivity\":{\"gland\":\"sociability\"}},\"obstacle_avoid\":{\"echo_hold\":0.9,\"network\":{\"hidden\":6,\"hidden_weights\":[[0.6244765523105303,-0.9961624737574165,0.8498310030011214],[-0.5596589359261087,2.084650452751933,-1.6244114552227644],[-0.7077277686800905,0.021199641247974764,-0.2601131889560446],[-0.0525434057270792,0.44501786734730503,0.14671554375626455],[0.9327427765174879,1.635584149120952,-1.2474798580167787],[0.04440536579462113,1.3568461843472026,0.026430855952375393]],\"inputs\":2,\"output_weights\":[[-0.5636948054971278,1.3012304918015722,1.2283924672283273,0.6766450183358537,-0.7126103653925143,1.1471085205102427,-0.04635410005410241],[0.17614182474163814,-0.36725229196505593,-0.9248012240563945,0.32550522006542626,0.020084236687826936,-0.33092862749123614,-0.49927606430125443]],\"outputs\":2},\"range_m\":1.5,\"sensitivity\":{\"gland\":\"obstacle\"}},\"seek_bin\":{\"network\":{\"hidden\":6,\"hidden_weights\":[[0.2631435690485744,-1.2805727802295088,0.5470265663199444,-0.01938483972910553],[0.8402747536905396,-0.540432594417763,-2.041385034836379,0.18259822894968397],[0.8017303332958247,-0.2658682093666858,0.6498775465914451,-0.5743902677418656],[-0.5489744121983716,0.7880637821213202,0.7518293279892572,-0.9418684214176943],[-0.41787227506658603,-5.5604104750031835,-0.7386772739546432,-0.6242017760830765],[0.3097764071063284,1.601124816896718,-0.12839199997917566,0.9741972532162203]],\"inputs\":3,\"output_weights\":[[-0.5452533472037226,0.5342545826439119,0.19345337237514404,0.6162815306730143,-0.053044074372231284,0.32968876669759517,0.7758740948469829],[0.10977978487688629,-0.4526098619216268,-0.48096273679154256,-0.011191884130486269,-0.5557850227858222,-0.32897591387789055,-0.37137696102363976]],\"outputs\":2},\"range_m\":8.0,\"sensitivity\":{\"gland\":\"delivery\"}},\"seek_power\":{\"network\":{\"hidden\":6,\"hidden_weights\":[[1.2703854737177074,-0.091975140210549,-1.2504095807822286,-0.47910070139231165],[-0.5351591123633995,0.9035274359039468,-0.4468552991804415,-1.6443097613775874],[-1.390453484463543,-3.8195559860430786,-1.4401069131027235,-0.1152108411455244],[0.3897768380493511,1.1438941621655705,0.1412918601210686,0.5610342872564731],[-0.0414926676226256,1.470466031959212,-0.15233862988602132,-0.23877146017718132],[-0.282765997965441,-1.545617150124411,-0.28747920125146337,1.3649113084644615]],\"inputs\":3,\"output_weights\":[[0.30873547335919554,-0.34538562963186153,0.26754443050823146,0.3592321985083971,0.6292996363808908,-0.7228706979411573,-0.1670583857500434],[0.4759706430492801,-0.43299543814722513,-0.06309212188220399,-0.3262389255822922,-0.6242170054049488,0.8828203334294596,0.40349669060933907]],\"outputs\":2},\"range_m\":8.0,\"sensitivity\":{\"gland\":\"energy\"}},\"seek_rubbish\":{\"network\":{\"hidden\":6,\"hidden_weights\":[[-0.38205340204696653,-0.8464735135986006,0.7240596171655912,-0.4662782759265515],[-0.2161066900093071,-1.1965356186730558,0.016597128618688964,0.5712507663378515],[1.5486582430349585,0.9770171198173015,1.3366240520821047,-0.4874178237904188],[1.0865589044166515,-1.263504965313639,0.14082963517663513,-0.6258067192196939],[-0.9446678881464982,0.1463162043825701,0.8309558760149225,0.08508683134781712],[1.2329805665361555,0.944961124398292,2.0415807857041246,-0.20343214714500452]],\"inputs\":3,\"output_weights\":[[-0.4148192330363729,-0.7117767949027952,0.4351928306637046,-0.22896783809329002,0.753665190231856,0.2249132431165254,0.5262033280913826],[0.5704979385033653,0.1130723282546255,0.1090248024583909,1.0107745988279984,-0.6021412317339697,0.7719849810051211,-0.7769077588430396]],\"outputs\":2},\"range_m\":8.0,\"sensitivity\":{\"gland\":\"hunger\"}},\"separation\":{\"network\":{\"hidden\":6,\"hidden_weights\":[[-0.21467499263237033,0.11773280964800104,-0.6730519127467242,-1.4251678291005199],[0.041786207557927654,0.528810307787196,0.3352478307718109,1.8583102360343084],[0.25175903674006994,-0.8880051303715046,0.17826140798303725,1.434893160008631],[0.060245305377856925,-0.46704456534591854,-0.5174950589864021,1.9288605962193939],[0.23389485296541243,0.44632959899954877,-0.44203738739817205,1.1597618322739325],[0.04336276767896414,0.37453647775034254,-0.346738176985804,0.024092154635995698]],\"inputs\":3,\"output_weights\":[[0.03994234484095887,0.6983257154377456,0.31324612739239344,-0.5056831570421313,0.001905712236810638,0.8969161200038085,-0.4734075074615474],[-0.025115590976864027,0.06407872935456713,-0.7627590421393916,0.17715819443246694,0.6664658094015704,0.020996697052473142,0.01822997591594306]],\"outputs\":2},\"range_m\":1.5,\"sensitivity\":{\"gland\":\"crowding\"}}},\"training\":{\"epochs\":1500,\"learning_rate\":0.02,\"samples\":256,\"seed\":1},\"version\":1,\"wander\":{\"forward_fraction\":0.7,\"hormone_damping\":1.0,\"look_around_every_s\":8.0,\"look_around_s\":4.5,\"restless_s\":3.0,\"restless_turn_fraction\":0.6,\"restless_turn_s\":2.0,\"turn_jitter_fraction\":0.05,\"turn_max_fraction\":0.25}},\"robot_counts\":[1,2,3,4,5,6,7],\"runs\":[{\"index\":0,\"repetition\":0,\"robots\":1,\"seed\":1162586762222787},{\"index\":1,\"repetition\":1,\"robots\":1,\"seed\":5606130136705479},{\"index\":2,\"repetition\":2,\"robots\":1,\"seed\":2502456965647148},{\"index\":3,\"repetition\":3,\"robots\":1,\"seed\":8837620836727884},{\"index\":4,\"repetition\":4,\"robots\":1,\"seed\":3100055648144921},{\"index\":5,\"repetition\":5,\"robots\":1,\"seed\":8837952979486553},{\"index\":6,\"repetition\":6,\"robots\":1,\"seed\":4602761986737629},{\"index\":7,\"repetition\":7,\"robots\":1,\"seed\":3894581190652758},{\"index\":8,\"repetition\":8,\"robots\":1,\"seed\":6598149124439213},{\"index\":9,\"repetition\":9,\"robots\":1,\"seed\":8773324441740378},{\"index\":10,\"repetition\":0,\"robots\":2,\"seed\":2629973157251917},{\"index\":11,\"repetition\":1,\"robots\":2,\"seed\":295475564992154},{\"index\":12,\"repetition\":2,\"robots\":2,\"seed\":7103264160627283},{\"index\":13,\"repetition\":3,\"robots\":2,\"seed\":3947970109282098},{\"index\":14,\"repetition\":4,\"robots\":2,\"seed\":8016681969514302},{\"index\":15,\"repetition\":5,\"robots\":2,\"seed\":8414863766068277},{\"index\":16,\"repetition\":6,\"robots\":2,\"seed\":3760803148828699},{\"index\":17,\"repetition\":7,\"robots\":2,\"seed\":8689508969348542},{\"index\":18,\"repetition\":8,\"robots\":2,\"seed\":3510386483853485},{\"index\":19,\"repetition\":9,\"robots\":2,\"seed\":1766378384704667},{\"index\":20,\"repetition\":0,\"robots\":3,\"seed\":890319308087797},{\"index\":21,\"repetition\":1,\"robots\":3,\"seed\":7237410517144783},{\"index\":22,\"repetition\":2,\"robots\":3,\"seed\":6232160010940692},{\"index\":23,\"repetition\":3,\"robots\":3,\"seed\":1899311191768295},{\"index\":24,\"repetition\":4,\"robots\":3,\"seed\":5864098821472739},{\"index\":25,\"repetition\":5,\"robots\":3,\"seed\":3539251938142290},{\"index\":26,\"repetition\":6,\"robots\":3,\"seed\":6903727739348070},{\"index\":27,\"repetition\":7,\"robots\":3,\"seed\":4519914568540054},{\"index\":28,\"repetition\":8,\"robots\":3,\"seed\":934545573930617},{\"index\":29,\"repetition\":9,\"robots\":3,\"seed\":7859101517248379},{\"index\":30,\"repetition\":0,\"robots\":4,\"seed\":3902254216815470},{\"index\":31,\"repetition\":1,\"robots\":4,\"seed\":1769267702501293},{\"index\":32,\"repetition\":2,\"robots\":4,\"seed\":8958271146820913},{\"index\":33,\"repetition\":3,\"robots\":4,\"seed\":1472367298102462},{\"index\":34,\"repetition\":4,\"robots\":4,\"seed\":4413769417127126},{\"index\":35,\"repetition\":5,\"robots\":4,\"seed\":7836378581631360},{\"index\":36,\"repetition\":6,\"robots\":4,\"seed\":132300767135865},{\"index\":37,\"repetition\":7,\"robots\":4,\"seed\":3122102374096643},{\"index\":38,\"repetition\":8,\"robots\":4,\"seed\":6869822005474874},{\"index\":39,\"repetition\":9,\"robots\":4,\"seed\":1224948860089931},{\"index\":40,\"repetition\":0,\"robots\":5,\"seed\":596658801772001},{\"index\":41,\"repetition\":1,\"robots\":5,\"seed\":1840865473314675},{\"index\":42,\"repetition\":2,\"robots\":5,\"seed\":2475603551576830},{\"index\":43,\"repetition\":3,\"robots\":5,\"seed\":8247345499833719},{\"index\":44,\"repetition\":4,\"robots\":5,\"seed\":7145152746711776},{\"index\":45,\"repetition\":5,\"robots\":5,\"seed\":3820329461691485},{\"index\":46,\"repetition\":6,\"robots\":5,\"seed\":1517585757656258},{\"index\":47,\"repetition\":7,\"robots\":5,\"seed\":2732807608256276},{\"index\":48,\"repetition\":8,\"robots\":5,\"seed\":3717327251546945},{\"index\":49,\"repetition\":9,\"robots\":5,\"seed\":756270107072403},{\"index\":50,\"repetition\":0,\"robots\":6,\"seed\":8238905877100974},{\"index\":51,\"repetition\":1,\"robots\":6,\"seed\":6890533017604875},{\"index\":52,\"repetition\":2,\"robots\":6,\"seed\":5119189094690712},{\"index\":53,\"repetition\":3,\"robots\":6,\"seed\":5504852636170734},{\"index\":54,\"repetition\":4,\"robots\":6,\"seed\":8336190865780938},{\"index\":55,\"repetition\":5,\"robots\":6,\"seed\":5454893281614871},{\"index\":56,\"repetition\":6,\"robots\":6,\"seed\":1954629311099199},{\"index\":57,\"repetition\":7,\"robots\":6,\"seed\":7114834911930961},{\"index\":58,\"repetition\":8,\"robots\":6,\"seed\":3761834608029017},{\"index\":59,\"repetition\":9,\"robots\":6,\"seed\":8626610908142249},{\"index\":60,\"repetition\":0,\"robots\":7,\"seed\":8384355823486713},{\"index\":61,\"repetition\":1,\"robots\":7,\"seed\":4706024952162695},{\"index\":62,\"repetition\":2,\"robots\":7,\"seed\":1413065596094899},{\"index\":63,\"repetition\":3,\"robots\":7,\"seed\":1321287658199565},{\"index\":64,\"repetition\":4,\"robots\":7,\"seed\":6289217438791162},{\"index\":65,\"repetition\":5,\"robots\":7,\"seed\":5966037683045995},{\"index\":66,\"repetition\":6,\"robots\":7,\"seed\":3381045015135476},{\"index\":67,\"repetition\":7,\"robots\":7,\"seed\":6739823457059032},{\"index\":68,\"repetition\":8,\"robots\":7,\"seed\":1421161213518594},{\"index\":69,\"repetition\":9,\"robots\":7,\"seed\":2264177189636458}],\"runs_per_count\":10,\"scenario\":{\"document\":{\"arena\":{\"height_m\":16.0,\"wall_thickness_m\":0.2,\"width_m\":16.0},\"battery\":{\"capacity_j\":4000,\"charge_w\":40.0,\"idle_drain_w\":2.0,\"initial_fraction\":1.0,\"motion_drain_j_per_m\":10.0},\"bins\":[{\"center_m\":[8.0,8.0],\"marker\":\"entrance\",\"opening_side\":\"south\",\"opening_width_m\":1.6,\"size_m\":3.0,\"wall_thickness_m\":0.1}],\"camera\":{\"fov_deg\":60,\"max_blobs\":24,\"range_m\":8.0},\"chargers\":[{\"center_m\":[2.0,14.0],\"radius_m\":0.5},{\"center_m\":[14.0,14.6],\"radius_m\":0.5},{\"center_m\":[2.0,1.6],\"radius_m\":0.5}],\"crash\":{\"policy\":\"disable\",\"stall_s\":5.0,\"stuck_s\":2.0},\"description\":\"The paper's figure 3: one bin in the centre surrounded by obstacles, three charging stations far from it, twenty pieces of rubbish, robots starting by the bin.\",\"metrics\":{\"coverage_cell_m\":1.0,\"sample_interval_s\":1.0},\"name\":\"world1\",\"obstacles\":[{\"center_m\":[8.0,11.2],\"shape\":\"rectangle\",\"size_m\":[1.8,0.6]},{\"center_m\":[11.2,8.6],\"shape\":\"rectangle\",\"size_m\":[0.6,1.6]},{\"center_m\":[4.8,7.4],\"shape\":\"rectangle\",\"size_m\":[0.6,1.6]},{\"angle_deg\":45,\"center_m\":[10.9,5.0],\"shape\":\"rectangle\",\"size_m\":[1.2,0.6]},{\"angle_deg\":45,\"center_m\":[5.1,11.0],\"shape\":\"rectangle\",\"size_m\":[1.2,0.6]},{\"center_m\":[3.0,4.0],\"radius_m\":0.6,\"shape\":\"circle\"},{\"shape\":\"polygon\",\"vertices_m\":[[12.6,12.0],[13.8,12.4],[13.4,13.2],[12.2,12.8]]},{\"shape\":\"polygon\",\"vertices_m\":[[12.8,2.6],[13.6,2.6],[14.0,3.3],[13.6,4.0],[12.8,4.0],[12.4,3.3]]}],\"robot\":{\"density_kg_per_m2\":150,\"dock_margin_m\":0.1,\"gripper_reach_m\":0.25,\"gripper_width_m\":0.38,\"length_m\":0.45,\"max_angular_accel_dps2\":180,\"max_linear_accel_mps2\":1.0,\"max_speed_mps\":0.5,\"max_turn_rate_dps\":90,\"max_wheel_speed_mps\":0.5,\"wheel_base_m\":0.33,\"width_m\":0.38},\"rubbish\":{\"clearance_m\":0.3,\"count\":20},\"sonar\":{\"angles_deg\":[12,-12],\"lateral_offset_m\":0.19,\"max_range_m\":5.0,\"min_range_m\":0.1},\"start\":{\"areas\":[{\"center_m\":[8.0,5.6],\"size_m\":[3.0,1.5]}],\"heading_deg\":\"random\",\"spacing_m\":0.7},\"timing\":{\"position_iterations\":3,\"substeps\":4,\"tick_s\":0.1,\"velocity_iterations\":8}},\"name\":\"world1\"},\"seed\":1,\"speed\":0.0,\"trace_interval_s\":0.0,\"version\":1}\n"
  },
  "kind": "ConfigMap",
  "metadata": {
    "labels": {
      "app.kubernetes.io/component": "plan",
      "app.kubernetes.io/name": "endoswarm",
      "endoswarm/plan": "a7aaa0fb93e391c8"
    },
    "name": "endoswarm-plan-a7aaa0fb93e391c8"
  }
}
---
{
  "apiVersion": "v1",
  "kind": "PersistentVolumeClaim",
  "metadata": {
    "labels": {
      "app.kubernetes.io/component": "storage",
      "app.kubernetes.io/name": "endoswarm",
      "endoswarm/plan": "a7aaa0fb93e391c8"
    },
    "name": "endoswarm-results"
  },
  "spec": {
    "accessModes": [
      "ReadWriteMany"
    ],
    "resources": {
      "requests": {
        "storage": "1Gi"
      }
    }
  }
}
---
{
  "apiVersion": "v1",
  "kind": "Pod",
  "metadata": {
    "labels": {
      "app.kubernetes.io/component": "storage",
      "app.kubernetes.io/name": "endoswarm",
      "endoswarm/plan": "a7aaa0fb93e391c8"
    },
    "name": "endoswarm-results"
  },
  "spec": {
    "containers": [
      {
        "command": [
          "sleep",
          "infinity"
        ],
        "image": "endoswarm:latest",
        "imagePullPolicy": "IfNotPresent",
        "name": "shell",
        "resources": {
          "requests": {
            "cpu": "10m",
            "memory": "16Mi"
          }
        },
        "securityContext": {
          "allowPrivilegeEscalation": false,
          "capabilities": {
            "drop": [
              "ALL"
            ]
          },
          "readOnlyRootFilesystem": true
        },
        "volumeMounts": [
          {
            "mountPath": "/results",
            "name": "results"
          }
        ]
      }
    ],
    "securityContext": {
      "fsGroup": 10001,
      "runAsGroup": 10001,
      "runAsNonRoot": true,
      "runAsUser": 10001,
      "seccompProfile": {
        "type": "RuntimeDefault"
      }
    },
    "volumes": [
      {
        "name": "results",
        "persistentVolumeClaim": {
          "claimName": "endoswarm-results"
        }
      }
    ]
  }
}
---
{
  "apiVersion": "batch/v1",
  "kind": "Job",
  "metadata": {
    "labels": {
      "app.kubernetes.io/component": "sweep",
      "app.kubernetes.io/name": "endoswarm",
      "endoswarm/plan": "a7aaa0fb93e391c8"
    },
    "name": "endoswarm-sweep-a7aaa0fb93e391c8"
  },
  "spec": {
    "backoffLimitPerIndex": 3,
    "completionMode": "Indexed",
    "completions": 70,
    "maxFailedIndexes": 7,
    "parallelism": 8,
    "podFailurePolicy": {
      "rules": [
        {
          "action": "FailIndex",
          "onExitCodes": {
            "containerName": "run",
            "operator": "In",
            "values": [
              2
            ]
          }
        },
        {
          "action": "Ignore",
          "onPodConditions": [
            {
              "status": "True",
              "type": "DisruptionTarget"
            }
          ]
        }
      ]
    },
    "template": {
      "metadata": {
        "labels": {
          "app.kubernetes.io/component": "sweep",
          "app.kubernetes.io/name": "endoswarm",
          "endoswarm/plan": "a7aaa0fb93e391c8"
        }
      },
      "spec": {
        "containers": [
          {
            "command": [
              "endoswarm",
              "run",
              "--plan",
              "/plan/plan.json",
              "--out",
              "/results/a7aaa0fb93e391c8",
              "--index",
              "$(TASK_INDEX)"
            ],
            "env": [
              {
                "name": "TASK_INDEX",
                "valueFrom": {
                  "fieldRef": {
                    "fieldPath": "metadata.annotations['batch.kubernetes.io/job-completion-index']"
                  }
                }
              }
            ],
            "image": "endoswarm:latest",
            "imagePullPolicy": "IfNotPresent",
            "name": "run",
            "resources": {
              "limits": {
                "memory": "1Gi"
              },
              "requests": {
                "cpu": "1",
                "memory": "256Mi"
              }
            },
            "securityContext": {
              "allowPrivilegeEscalation": false,
              "capabilities": {
                "drop": [
                  "ALL"
                ]
              },
              "readOnlyRootFilesystem": true
            },
            "volumeMounts": [
              {
                "mountPath": "/results",
                "name": "results"
              },
              {
                "mountPath": "/plan",
                "name": "plan",
                "readOnly": true
              }
            ]
          }
        ],
        "restartPolicy": "Never",
        "securityContext": {
          "fsGroup": 10001,
          "runAsGroup": 10001,
          "runAsNonRoot": true,
          "runAsUser": 10001,
          "seccompProfile": {
            "type": "RuntimeDefault"
          }
        },
        "volumes": [
          {
            "name": "results",
            "persistentVolumeClaim": {
              "claimName": "endoswarm-results"
            }
          },
          {
            "configMap": {
              "name": "endoswarm-plan-a7aaa0fb93e391c8"
            },
            "name": "plan"
          }
        ]
      }
    }
  }
}
