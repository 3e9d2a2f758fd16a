# Read by ctest (CMakeLists.txt adds it to each test folder): the tests labelled `slow`, whole
# experiments on a 3.5-minute corpus that took 90–200 s each under ASan+UBSan. scripts/test.sh
# runs them in the Release stage and leaves them out of the sanitizer stage; the code they run is
# run there too, by Experiment.RealTakeQuickWritesEverything, Experiment.CancelledOrFailedRun…,
# AppState.EachTestTakeShowsItsOwnAudioAndTable2sNumbers (several test takes) and the AlphaSweep
# tests. Lag.FindsThePlantedLagOfTheSynthCorpus (three 90 s corpora: 7 s in Release, 199 s under
# ASan) likewise; Lag.CommandWrites… and every experiment run the lag analysis there.
# CcaContext.AutoOnALaggedCorpus… (an experiment on a 3-minute corpus) likewise: the context's
# training runs there in AlphaSweep.WithACcaContext…, the choice of K in CcaContext.Auto…. The
# Kfold experiments (two kfold:3 runs
# of a 30 s take: 27 s in Release; the real take under kfold:6) likewise; under ASan the kfold
# rule and the pooled metrics run there (Kfold.*, Pooled.*), the pooled run itself in Release only.
# A name that is not in the folder ctest is reading is ignored.
set_tests_properties(
  Experiment.SameSeedSameTable2AndEveryOutput
  Experiment.CliPredictOnAnotherWav
  Experiment.PlantedSignalSmall
  Experiment.SeveralTestTakesGetPerTakeRowsThatTheFolderReproduces
  Lag.FindsThePlantedLagOfTheSynthCorpus
  CcaContext.AutoOnALaggedCorpusChoosesKAndTable1AddsTheLaggedRows
  Kfold.SynthTakeEveryFrameTestedOnceAndTheSameSeedGivesTheSameTables
  Kfold.RealTakeSixFolds
  Kfold.TwoTakesCutInTimeOrAssignedWhole
  PROPERTIES LABELS slow)
