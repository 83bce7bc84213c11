"""NS campaigns: grid -> designs -> cases -> records -> data set, and their verification.

* :mod:`.designs` -- grid points (AR, k, Re) and sized (mass, AR, k) cases -> NS designs, through
  the sizing physics functions; the order of a grid campaign;
* :mod:`.batch` -- the one NS batch runner (resumable; serial, MPI or Dask executor): every study is a
  plan of cases (case id, design, settings) run by it;
* :mod:`.records` -- the one versioned per-case record (schema 2) and its validating reader;
* :mod:`.database` -- records -> the training data set (``navier_stokes.csv``) and the grid campaign;
* :mod:`.fig6` -- NS verification of sized designs (Fig. 6) and closing the loop;
* :mod:`.grid_convergence` -- the discretisation-error estimate of a resolution study;
* :mod:`.mesh_ladders` -- the resolution studies' ladders and the converged value (target) of each;
* :mod:`.mesh_correction` -- the multi-fidelity mesh correction r(AR, k, Re) of the medium-level
  database, learned from the resolution studies' finer levels;
* :mod:`.resolution_study`, :mod:`.resolution_report` -- the resolution studies (plan, read-back,
  summary, the box GCI table); :mod:`.validation_wu_sun`, :mod:`.validation_revolving` -- the
  validations against published flapping and revolving wings; :mod:`.case_cost` -- what a case costs;
* :mod:`.adaptive_sampling`, :mod:`.kinematics_plan`, :mod:`.kinematics_fit` -- the five-input campaign
  over (AR, k, Re, A, delta): Sobol start set, relevance, adaptive batches, stopping rule and learning
  curve; its plan and ladders; its data set, fits (NS and NS / quasi-steady) and the correction-transfer check;
* :mod:`.ns_comparisons`, :mod:`.lift_histories`, :mod:`.campaign_progress` -- NS data sets compared,
  Fig. 7a's histories, a campaign's progress; :mod:`.run_outputs` -- what a run script records beside
  its numbers (folders, JSON/CSV, figures, machine and run context).
"""
