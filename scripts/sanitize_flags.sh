# One clang build serves both the sanitized test run and the fuzz targets: every library is
# compiled with ASan + UBSan and libFuzzer's coverage instrumentation (fuzzer-no-link); the
# tests link gtest's main, the fuzz targets libFuzzer's. Sourced by test.sh and fuzz.sh.
# Line tables only (not full debug info): sanitizer reports keep file:line, the compile is cheaper.
TNR_SANITIZE_FLAGS=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG"
  -DCMAKE_CXX_COMPILER=clang++-14 -DTNR_SANITIZE=ON
  -DTNR_BUILD_FUZZERS=ON -DTNR_BUILD_TESTS=ON -DTNR_BUILD_BENCHMARKS=OFF)

# The sanitized run leaves out the minute-long end-to-end runs whose code the rest of the suite
# already runs under the sanitizers (measured 2026-12-18, docs/ci.md: each is 5-20x slower under
# ASan than in the release run, which keeps all of them):
#  - the in-process teach/repeat passes TeachRepeat.* (80-120 s each under ASan): the same
#    TeachMapper / RepeatLocaliser / ICP paths run through the CLI in TeachRepeatCli.*;
#  - the pruner's Table I ordering and determinism runs (300 s, 45 s): LOCALISES, the graph and
#    Dijkstra run in PruneSim.TheRouteIsSeen..., PruneCli.* and Localises.*;
#  - the demo (teach, prune, repeat and a 30 s closed loop), the closed loop's runs and the
#    pruned-map repeat through the CLI: each re-runs a teach + prune under ASan in its own
#    process (220-250 s idle, past the 300 s test timeout beside other load), and the live
#    ones need the simulator's real time, which ASan's ray casting does not keep under load.
#    Their parts run under the sanitizers on their own: the runtime's pieces in
#    PathTracker.*, SafetyMonitor.*, ObstacleCorridor.*, LatestSlot.*, SpscRing.*, the served
#    robot in RobotServer.*, the bus in SlcanUdpBus.*, teach and Ctrl-C in TeachRepeatCli.*,
#    the status socket and sd_notify in StatusServer.*, ServiceNotifier.* (the network-namespace
#    drive RepeatDriveCli.TheSameDrive... is a closed-loop run too, and StatusCli.* simulates,
#    teaches and replays a pass: 140 s under ASan against 15 s in release);
#  - the screened prune through the CLI (174 s under ASan: two prunes, a teach and a training)
#    and the loop world's teach + loop closing (an 85 m pass): the screen and the screened
#    tester run in LocalisesScreen.*, the pose graph and the loop candidates in PoseGraph.* and
#    LoopCandidates.*, a refused map in LoopCloseCli.AMapThatIsNot...;
#  - the passes that end early, the tilt held to gravity and the route's elevation map through
#    the CLI (each process simulates and teaches a pass first: 25-47 s, 233 s and 93-99 s each
#    under ASan, against 1-4, 10 and 4 s in release): the odometry replay's clock check and the
#    refused logs in TnrOdom.*, the map store's verification and temporaries in MapStore.*,
#    the gravity correction in GravityTilt.*, the elevation map at UTM scale in ElevationCli.*;
#  - the Debian package's checks Package.* (tests/package/): they pack and lint the release
#    build's binary, which a sanitized tnr is not; the config lookup and the units still run.
TNR_SANITIZE_SKIP='^(Package\.|TeachRepeat\.|PruneSim\.HallwayKeepsAFractionBelowTheForest$|PruneSim\.DeterministicAndThreadCountIndependent$|Cli\.DemoTeachesPrunesAndRepeatsASimulatedRoute$|ClosedLoop\.|RepeatDriveCli\.(CtrlC|TheSameDrive)|StatusCli\.|TeachRepeatCli\.PrunedMapStillLocalisesTheRepeatAtItsOffset$|EnvelopeCli\.PruneSkips|LoopCloseCli\.ATeachPass|PassIntegrity\.|TeachGravity\.|MapExportCli\.)'
