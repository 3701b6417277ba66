# Read by ctest after the tests gtest_discover_tests found (tests/CMakeLists.txt): the tests that
# take more than 1 s of a native release run (whole missions through the CLI or the explorer,
# soaks, bench paper, the built-in worlds' ground truth, the ROS node against a roscore) get the
# label `slow` beside their module's. Under qemu they take from tens of seconds to minutes each:
# the arm64 test preset leaves them out (docs/arm64.md); every other preset runs them.
# The pytest suite's slow tests (marked `slow`) are the test python.pytest_slow, labelled where
# tests/CMakeLists.txt adds it.
set_tests_properties(
  BenchPaperCli.QuickRunWritesCompleteConsistentTables
  BenchTerrainCli.QuickRunGivesTheSameResultsOnEveryStorage
  BoundCli.NoMoreThanTheDemoMissionDroveToT99
  Examples.SmallMissionFromCodeGivesTheCLIsMission
  ExploreCli.ApproachRadiiAreTheExplorersUnlessGiven
  ExploreCli.DriftSeedAndScaleChangeTheDriftAlone
  ExploreCli.EachStrategyExploresTheDemoAndReportsItsEfficiency
  ExploreCli.FusionConflictRuleIsOnByDefaultAndCanBeTurnedOff
  ExploreCli.SameSeedSameReportAndEveryStorageTheSameMap
  ExploreCli.WithoutDriftTheObservedCoverageIsTheCoverage
  ExploreCli.WritesEveryOutputWithTheReportFields
  PaperResultsScript.ThePageHoldsTheRunsResultsAndTheCommand
  ResumeCli.KilledMissionsLastAutosaveLoadsMatchesAndResumesToTheEnd
  SoakCli.PerfectLocalizationObservesWhatTheMapKnows
  SoakCli.SameSeedSameRun
  SoakCli.ShortTourSeriesIsCompleteAndConsistent
  SoakSeries.MapMemoryGrowsOnlyWithKnownCells
  StrategyPlots.BadInputExitsWithCode2NamingTheProblem
  StrategyPlots.DrawsAPngPerWorldWithACurvePerMissionColouredByStrategy
  StrategyPlots.ObservedDrawsTheObservedCoverageIntoItsOwnFile
  TargetsScript.BadSetsAndOptionsExitWithCode2NamingTheProblem
  TargetsScript.EveryMissionRunsWithItsStrategyAndOldFoldersCountAsThePapers
  TargetsScript.RunsMissionsKeepsFinishedOnesAndSaysWhatItSkipped
  UsageErrors.UnknownOptionsMissingValuesAndBadNumbersInEverySubcommand
  PROPERTIES LABELS "cli;slow")
set_tests_properties(
  ExplorerMission.EveryStorageMakesTheSameDecisions
  ExplorerStrategies.ALocalGoalIsLeftBeforeTheRobotStopsAtIt
  ExplorerStrategies.EveryStorageMakesTheSameTourDecisions
  ExplorerStrategies.TourIsNoLongerThanThePapersOnTheTJunction
  PROPERTIES LABELS "explore;slow")
set_tests_properties(
  ReportHtmlInChromium.RendersEveryPartAndTheMapPicture
  PROPERTIES LABELS "report;slow")
set_tests_properties(
  NodeIntegration.AKilledNodeResumesItsAutosaveAndSavesAtShutdown
  NodeIntegration.ElevationTilesAndTheSnapshotRebuildTheNodesMap
  NodeIntegration.ExplorationOverRosCoversTheDemoTunnelAsTheMissionDoes
  NodeIntegration.FastReplaysArePacedOrCountedNeverLostSilently
  NodeIntegration.ReplayedBagGivesTheOfflineMap
  PROPERTIES LABELS "ros;slow")
set_tests_properties(
  HeightMeasurementBuilder.FreeSpaceColumnsAtTheirBoundariesAreTheDefinition
  HeightMeasurementBuilder.FreeSpaceTestMatchesBruteForceOnRandomClouds
  PROPERTIES LABELS "sensor;slow")
set_tests_properties(
  BuiltinWorlds.NetworkIsKilometresOfTunnelsUnderACeiling
  PROPERTIES LABELS "sim;slow")
set_tests_properties(
  OctomapAgreement.RandomCloudsGiveOctoMapsLogOddsInEveryVoxel
  OctomapAgreement.TunnelScanGivesOctoMapsLogOddsInEveryVoxel
  PROPERTIES LABELS "map3d;slow")
