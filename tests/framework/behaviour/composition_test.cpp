// Composition files and containers: load_composition errors; `vantage run` refusing bad input
// with a clear message and a non-zero exit (never a crash); components loaded into and unloaded
// from a running `vantage container` by other processes (`vantage component ...`).

#include <atomic>
#include <mutex>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vantage/container.hpp>
#include <vantage/executor.hpp>

#include "child_process.hpp"
#include "test_support.hpp"
#include <std_msgs/msg/string.hpp>

namespace vantage {
namespace {

using testing::ChildProcess;
using testing::CommandResult;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::run_vantage;
using testing::TempDir;
using testing::unique_name;
using testing::wait_for;

// --------------------------------------------------------------------------------------------
// load_composition

TEST(CompositionFileTest, FullFileGivesTheContainerAndItsComponents) {
  TempDir dir;
  dir.write("all.yaml", "/**:\n  ros__parameters: {period_s: 0.5}\n");
  dir.write("talker.yaml", "/robot/talker:\n  ros__parameters: {message: from file}\n");
  const auto path =
      dir.write("composition.yaml",
                "container: {name: robot, executor: multi_threaded, threads: 2}\n"  // 1
                "parameter_files: [all.yaml]\n"                                     // 2
                "parameters: {use_sim_time: false}\n"                               // 3
                "components:\n"                                                     // 4
                "  - class: vantage::demo::Talker\n"                                // 5
                "    name: talker\n"                                                // 6
                "    namespace: /robot\n"                                           // 7
                "    parameters: {message: inline}\n"                               // 8
                "    parameter_files: [talker.yaml]\n"                              // 9
                "    remappings: {chatter: /robot/chat}\n"                          // 10
                "    autostart: false\n"                                            // 11
                "  - class: vantage::demo::Listener\n");                            // 12
  auto c = load_composition(path);
  ASSERT_TRUE(c.has_value()) << c.error().message;
  EXPECT_EQ(c->container_name, "robot");
  EXPECT_EQ(c->executor, "multi_threaded");
  EXPECT_EQ(c->threads, 2);
  ASSERT_EQ(c->global_parameters.size(), 1u);
  EXPECT_EQ(c->global_parameters[0].name, "use_sim_time");
  EXPECT_EQ(c->global_parameters[0].value, ParameterValue(false));
  ASSERT_EQ(c->components.size(), 2u);

  const ComponentSpec& talker = c->components[0];
  EXPECT_EQ(talker.class_name, "vantage::demo::Talker");
  EXPECT_EQ(talker.name, "talker");
  EXPECT_EQ(talker.node_namespace, "/robot");
  EXPECT_FALSE(talker.autostart);
  EXPECT_EQ(talker.source, path.string() + ":5");
  ASSERT_EQ(talker.parameters.size(), 1u);
  EXPECT_EQ(talker.parameters[0].value, ParameterValue("inline"));
  EXPECT_EQ(talker.parameters[0].source, path.string() + ":8");
  // Relative parameter files are found next to the composition; global ones come first.
  ASSERT_EQ(talker.parameter_files.size(), 2u);
  EXPECT_EQ(talker.parameter_files[0].path, (dir.path() / "all.yaml").string());
  EXPECT_EQ(talker.parameter_files[1].path, (dir.path() / "talker.yaml").string());
  ASSERT_EQ(talker.remappings.size(), 1u);
  EXPECT_EQ(talker.remappings[0].from, "chatter");
  EXPECT_EQ(talker.remappings[0].to, "/robot/chat");

  const ComponentSpec& listener = c->components[1];
  EXPECT_EQ(listener.name, "");
  EXPECT_EQ(listener.node_namespace, "/");
  EXPECT_TRUE(listener.autostart);
  EXPECT_EQ(listener.parameter_files.size(), 1u);
}

struct BadComposition {
  std::string name;
  std::string text;
  std::string expected;  ///< in the message, after "<path>:"
};

class BadCompositionTest : public ::testing::TestWithParam<BadComposition> {};

TEST_P(BadCompositionTest, IsRejectedWithFileLineAndKey) {
  TempDir dir;
  const auto path = dir.write("composition.yaml", GetParam().text);
  auto c = load_composition(path);
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().code, ComponentError::kComposition);
  EXPECT_THAT(c.error().message, HasSubstr(path.string() + ":" + GetParam().expected));
}

INSTANTIATE_TEST_SUITE_P(
    CompositionFileTest, BadCompositionTest,
    ::testing::Values(
        BadComposition{"MalformedYaml", "components:\n  - class: [a\n", "3"},
        BadComposition{"UnknownTopLevelKey", "components: []\nextra: 1\n", "2:"},
        BadComposition{"UnknownContainerKey", "container: {name: c, treads: 2}\ncomponents: []\n",
                       "1:"},
        BadComposition{"UnknownComponentKey",
                       "components:\n  - class: vantage::demo::Talker\n    paramters: {a: 1}\n",
                       "3:"},
        BadComposition{"WrongExecutorName", "container:\n  executor: fastest\ncomponents: []\n",
                       "2:"},
        BadComposition{"ThreadsOutOfRange", "container:\n  threads: 100\ncomponents: []\n", "2:"},
        BadComposition{"MissingComponents", "container: {name: c}\n", "1:"},
        BadComposition{"ComponentsNotAList", "components: {class: x}\n", "1:"},
        BadComposition{"ComponentWithoutClass", "components:\n  - name: no_class\n", "2:"},
        BadComposition{"ParametersNotAMap", "components:\n  - class: x\n    parameters: [1, 2]\n",
                       "3:"},
        BadComposition{"RemappingsNotAMap", "components:\n  - class: x\n    remappings: [a, b]\n",
                       "3:"},
        BadComposition{"AutostartNotABool", "components:\n  - class: x\n    autostart: maybe\n",
                       "3:"}),
    [](const ::testing::TestParamInfo<BadComposition>& info) { return info.param.name; });

TEST(CompositionFileTest, BadExecutorNameIsNamedInTheMessage) {
  TempDir dir;
  const auto path = dir.write("c.yaml", "container:\n  executor: fastest\ncomponents: []\n");
  auto c = load_composition(path);
  ASSERT_FALSE(c.has_value());
  EXPECT_THAT(c.error().message, HasSubstr("'fastest'"));
  EXPECT_THAT(c.error().message, HasSubstr("single_threaded, multi_threaded or simulation"));
}

TEST(CompositionFileTest, UnknownKeyIsNamedInTheMessage) {
  TempDir dir;
  const auto path = dir.write("c.yaml", "components:\n  - class: x\n    paramters: {a: 1}\n");
  auto c = load_composition(path);
  ASSERT_FALSE(c.has_value());
  EXPECT_THAT(c.error().message, HasSubstr("paramters"));
}

TEST(CompositionFileTest, MissingFileIsReportedWithItsPath) {
  auto c = load_composition("/nonexistent/composition.yaml");
  ASSERT_FALSE(c.has_value());
  EXPECT_EQ(c.error().code, ComponentError::kComposition);
  EXPECT_THAT(c.error().message, HasSubstr("/nonexistent/composition.yaml"));
}

TEST(CompositionFileTest, MissingParameterFileIsReportedWithWhereItIsNamed) {
  TempDir dir;
  const auto path = dir.write("c.yaml",
                              "components:\n"
                              "  - class: x\n"
                              "    parameter_files: [missing.yaml]\n");
  auto c = load_composition(path);
  ASSERT_FALSE(c.has_value());
  EXPECT_THAT(c.error().message, HasSubstr((dir.path() / "missing.yaml").string()));
  EXPECT_THAT(c.error().message, HasSubstr(path.string() + ":3"));
}

TEST(CompositionFileTest, MalformedParameterFileIsReportedWithItsOwnLine) {
  TempDir dir;
  const auto params = dir.write("p.yaml", "/x:\n  ros__parameters:\n    a: [1\n");
  const auto path =
      dir.write("c.yaml", "components:\n  - class: x\n    parameter_files: [p.yaml]\n");
  auto c = load_composition(path);
  ASSERT_FALSE(c.has_value());
  EXPECT_THAT(c.error().message, HasSubstr(params.string() + ":"));
}

// --------------------------------------------------------------------------------------------
// `vantage run` on bad input: a clear message and exit code 1, never a crash

void expect_clean_failure(const CommandResult& r) {
  EXPECT_TRUE(r.finished) << r;
  EXPECT_EQ(r.signal, 0) << r;
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_THAT(r.err, HasSubstr("vantage run: ")) << r;
}

TEST(RunCommandTest, MissingCompositionFileExitsNonZeroNamingTheFile) {
  auto r = run_vantage({"run", "/nonexistent/composition.yaml"});
  expect_clean_failure(r);
  EXPECT_THAT(r.err, HasSubstr("/nonexistent/composition.yaml"));
}

TEST(RunCommandTest, MalformedCompositionFileExitsNonZeroWithTheLine) {
  TempDir dir;
  const auto path = dir.write("c.yaml", "container: {name: c}\ncomponents:\n  - class: [x\n");
  auto r = run_vantage({"run", path.string()});
  expect_clean_failure(r);
  EXPECT_THAT(r.err, HasSubstr(path.string() + ":"));
}

TEST(RunCommandTest, UnknownComponentClassExitsNonZeroNamingTheClassAndTheLine) {
  TempDir dir;
  const auto path = dir.write("c.yaml", "container: {name: " + unique_name("unknown") +
                                            "}\n"
                                            "components:\n"
                                            "  - class: vantage::demo::Listener\n"
                                            "  - class: vantage::behaviour::NoSuchComponent\n");
  auto r = run_vantage({"run", path.string()});
  expect_clean_failure(r);
  EXPECT_THAT(r.err, HasSubstr("'vantage::behaviour::NoSuchComponent'"));
  EXPECT_THAT(r.err, HasSubstr(path.string() + ":4"));
}

TEST(RunCommandTest, LibraryThatFailsToLoadExitsNonZeroNamingTheLibrary) {
  TempDir plugins;
  plugins.write("broken_plugin.components", "vantage::behaviour::Broken\n");
  const auto library = plugins.write("libbroken_plugin.so", "this is not an ELF shared object\n");
  TempDir dir;
  const auto path = dir.write("c.yaml", "container: {name: " + unique_name("broken") +
                                            "}\n"
                                            "components:\n"
                                            "  - class: vantage::behaviour::Broken\n");
  auto r =
      run_vantage({"run", path.string()}, {{"VANTAGE_COMPONENT_PATH", plugins.path().string()}});
  expect_clean_failure(r);
  EXPECT_THAT(r.err, HasSubstr("cannot load " + library.string()));
  EXPECT_THAT(r.err, HasSubstr("'vantage::behaviour::Broken'"));
  EXPECT_THAT(r.err, HasSubstr(path.string() + ":3"));
}

TEST(RunCommandTest, IndexedClassThatTheLibraryDoesNotRegisterExitsNonZero) {
  // A valid library (the test components) whose index also lists a class it does not provide.
  TempDir plugins;
  std::filesystem::create_symlink(
      testing::test_plugin_dir() / "libvantage_behaviour_test_components.so",
      plugins.path() / "libghost.so");
  plugins.write("ghost.components", "vantage::behaviour::Ghost\n");
  TempDir dir;
  const auto path = dir.write("c.yaml", "container: {name: " + unique_name("ghost") +
                                            "}\n"
                                            "components:\n"
                                            "  - class: vantage::behaviour::Ghost\n");
  auto r =
      run_vantage({"run", path.string()}, {{"VANTAGE_COMPONENT_PATH", plugins.path().string()}});
  expect_clean_failure(r);
  EXPECT_THAT(r.err, HasSubstr("does not register it"));
}

TEST(RunCommandTest, ComponentWhoseConstructorThrowsExitsNonZeroWithTheReason) {
  TempDir dir;
  const auto path = dir.write("c.yaml", "container: {name: " + unique_name("ctor") +
                                            "}\n"
                                            "components:\n"
                                            "  - class: vantage::behaviour::ThrowingConstructor\n");
  auto r = run_vantage({"run", path.string()});
  expect_clean_failure(r);
  EXPECT_THAT(r.err, HasSubstr("deliberate constructor failure"));
  EXPECT_THAT(r.err, HasSubstr(path.string() + ":3"));
}

TEST(RunCommandTest, RejectedParameterExitsNonZeroWithFileLineAndKey) {
  TempDir dir;
  const auto path = dir.write("c.yaml", "container: {name: " + unique_name("param") +
                                            "}\n"
                                            "components:\n"
                                            "  - class: vantage::demo::Talker\n"
                                            "    name: " +
                                            unique_name("talker") +
                                            "\n"
                                            "    parameters:\n"
                                            "      period_s: 0.0\n");
  auto r = run_vantage({"run", path.string()});
  expect_clean_failure(r);
  EXPECT_THAT(r.err, HasSubstr(path.string() + ":6"));
  EXPECT_THAT(r.err, HasSubstr("'period_s' = 0 is out of range [0.001, 3600]"));
}

TEST(RunCommandTest, GlobalParameterThatNoComponentDeclaresExitsNonZero) {
  TempDir dir;
  const auto path = dir.write("c.yaml", "container: {name: " + unique_name("global") +
                                            "}\n"
                                            "parameters: {speed_of_light: 3}\n"
                                            "components:\n"
                                            "  - class: vantage::demo::Listener\n"
                                            "    name: " +
                                            unique_name("listener") + "\n");
  auto r = run_vantage({"run", path.string()});
  expect_clean_failure(r);
  EXPECT_THAT(r.err, HasSubstr(path.string() + ":2"));
  EXPECT_THAT(r.err, HasSubstr("no component declares parameter 'speed_of_light'"));
}

TEST(RunCommandTest, WithoutAFileItExitsWithUsage) {
  auto r = run_vantage({"run"});
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_THAT(r.err, HasSubstr("missing composition file"));
}

TEST(RunCommandTest, RunningCompositionStopsCleanlyOnSigterm) {
  TempDir dir;
  const std::string listener = unique_name("listener");
  const auto path = dir.write("c.yaml", "container: {name: " + unique_name("sigterm") +
                                            "}\n"
                                            "components:\n"
                                            "  - class: vantage::demo::Listener\n"
                                            "    name: " +
                                            listener + "\n");
  ChildProcess run({testing::vantage_cli(), "run", path.string()});
  ASSERT_TRUE(run.wait_for_output("as /" + listener)) << run.output();
  run.stop();
  EXPECT_FALSE(run.had_to_be_killed());
  EXPECT_TRUE(run.exited_normally()) << run.output();
  EXPECT_EQ(run.exit_code(), 0) << run.output();
}

// --------------------------------------------------------------------------------------------
// Load and unload at run time, from other processes

/// Counts the std_msgs/String messages on a topic, from this test process.
class TopicProbe {
 public:
  explicit TopicProbe(const std::string& topic)
      : context_(testing::make_context()), node_("probe", options()), executor_(context_) {
    sub_ = node_.create_subscription<std_msgs::msg::String>(topic, QoS::default_qos(),
                                                            [this](const std_msgs::msg::String& m) {
                                                              std::lock_guard lock(mutex_);
                                                              last_ = m.data();
                                                              ++count_;
                                                            });
    executor_.add_node(node_);
    spinner_ = std::thread([this] { executor_.spin(); });
  }
  ~TopicProbe() {
    executor_.cancel();
    spinner_.join();
    executor_.remove_node(node_);
  }
  int count() const {
    std::lock_guard lock(mutex_);
    return count_;
  }
  std::string last() const {
    std::lock_guard lock(mutex_);
    return last_;
  }
  std::size_t publishers() const { return sub_->publisher_count(); }

 private:
  NodeOptions options() {
    NodeOptions o;
    o.context = context_;
    o.start_parameter_services = false;
    return o;
  }
  std::shared_ptr<Context> context_;
  Node node_;
  SingleThreadedExecutor executor_;
  std::shared_ptr<Subscription<std_msgs::msg::String>> sub_;
  std::thread spinner_;
  mutable std::mutex mutex_;
  int count_ = 0;
  std::string last_;
};

class RuntimeLoadTest : public ::testing::Test {
 protected:
  void SetUp() override {
    container_name_ = unique_name("ctr");
    container_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{testing::vantage_cli(), "container", container_name_});
  }
  CommandResult component(std::vector<std::string> args) {
    args.insert(args.begin(), "component");
    return run_vantage(std::move(args));
  }

  std::string container_name_;
  std::unique_ptr<ChildProcess> container_;
};

TEST_F(RuntimeLoadTest, LoadedComponentRunsAndStopsAfterUnload) {
  const std::string topic = testing::unique_topic("chatter");
  const std::string talker = unique_name("talker");
  TopicProbe probe(topic);

  auto load =
      component({"load", "/" + container_name_, "vantage::demo::Talker", "--name", talker, "-p",
                 "period_s:=0.05", "-p", "message:=runtime", "-r", "chatter:=" + topic});
  ASSERT_EQ(load.exit_code, 0) << load << container_->output();
  EXPECT_THAT(load.out, HasSubstr("Loaded component 1 into '/" + container_name_ +
                                  "' container node as '/" + talker + "'"));

  ASSERT_TRUE(wait_for([&] { return probe.count() >= 3; }, std::chrono::seconds(10)))
      << container_->output();
  EXPECT_EQ(probe.last().rfind("runtime: ", 0), 0u) << probe.last();

  auto list = component({"list", "/" + container_name_});
  ASSERT_EQ(list.exit_code, 0) << list;
  EXPECT_THAT(list.out, HasSubstr("/" + container_name_ + "\n  1  /" + talker + "\n"));

  auto unload = component({"unload", "/" + container_name_, "1"});
  ASSERT_EQ(unload.exit_code, 0) << unload;
  EXPECT_THAT(unload.out, HasSubstr("Unloaded component 1"));
  EXPECT_TRUE(container_->wait_for_output("unloaded /" + talker + " (id 1)"))
      << container_->output();
  // The container outlives the unload.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(container_->running())
      << "the container ended after the unload (signal " << container_->term_signal()
      << ", exit code " << container_->exit_code() << ")\n"
      << container_->err();

  // The talker's writer leaves the graph and no message arrives any more.
  ASSERT_TRUE(wait_for([&] { return probe.publishers() == 0; }, std::chrono::seconds(10)));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const int after_unload = probe.count();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(probe.count(), after_unload);

  auto empty = component({"list", "/" + container_name_});
  ASSERT_EQ(empty.exit_code, 0) << empty;
  EXPECT_THAT(empty.out, Not(HasSubstr(talker)));
  EXPECT_TRUE(container_->running()) << container_->output();
}

TEST_F(RuntimeLoadTest, ComponentsOfTheTestPluginPathLoadAndGetIncreasingIds) {
  const std::string a = unique_name("cfg_a");
  const std::string b = unique_name("cfg_b");
  auto first = component({"load", "/" + container_name_, "vantage::behaviour::Configurable",
                          "--name", a, "-p", "count:=4"});
  ASSERT_EQ(first.exit_code, 0) << first << container_->output();
  auto second = component({"load", "/" + container_name_, "vantage::behaviour::Configurable",
                           "--name", b, "--namespace", "/ns"});
  ASSERT_EQ(second.exit_code, 0) << second;
  EXPECT_THAT(second.out, HasSubstr("Loaded component 2"));
  EXPECT_THAT(second.out, HasSubstr("'/ns/" + b + "'"));

  auto list = component({"list"});  // every container on the domain
  ASSERT_EQ(list.exit_code, 0) << list;
  EXPECT_THAT(list.out,
              HasSubstr("/" + container_name_ + "\n  1  /" + a + "\n  2  /ns/" + b + "\n"));

  auto count = run_vantage({"param", "get", "/" + a, "count"});
  EXPECT_THAT(count.out, HasSubstr("Integer value is: 4")) << count;
}

TEST_F(RuntimeLoadTest, FailedLoadsExitNonZeroAndLeaveTheContainerRunning) {
  const std::string ctr = "/" + container_name_;
  auto unknown = component({"load", ctr, "vantage::behaviour::NoSuchComponent"});
  EXPECT_EQ(unknown.exit_code, 1) << unknown << container_->output();
  EXPECT_THAT(unknown.err, HasSubstr("failed to load component"));
  EXPECT_THAT(unknown.err, HasSubstr("'vantage::behaviour::NoSuchComponent'"));

  auto throws = component({"load", ctr, "vantage::behaviour::ThrowingConstructor"});
  EXPECT_EQ(throws.exit_code, 1) << throws;
  EXPECT_THAT(throws.err, HasSubstr("deliberate constructor failure"));

  auto bad_param = component({"load", ctr, "vantage::behaviour::Configurable", "--name",
                              unique_name("bad"), "-p", "count:=99"});
  EXPECT_EQ(bad_param.exit_code, 1) << bad_param;
  EXPECT_THAT(bad_param.err, HasSubstr("'count' = 99 is out of range [0, 10]"));

  auto unknown_param = component({"load", ctr, "vantage::behaviour::Configurable", "--name",
                                  unique_name("typo"), "-p", "cuont:=1"});
  EXPECT_EQ(unknown_param.exit_code, 1) << unknown_param;
  EXPECT_THAT(unknown_param.err, HasSubstr("unknown parameter 'cuont'"));

  auto bad_unload = component({"unload", ctr, "99"});
  EXPECT_EQ(bad_unload.exit_code, 1) << bad_unload;
  EXPECT_THAT(bad_unload.err, HasSubstr("no component with id 99"));

  EXPECT_TRUE(container_->running()) << container_->output();
  auto list = component({"list", ctr});
  ASSERT_EQ(list.exit_code, 0) << list;
  EXPECT_EQ(list.out, ctr + "\n");

  // A good load still works after the failures.
  auto good =
      component({"load", ctr, "vantage::demo::Listener", "--name", unique_name("listener")});
  EXPECT_EQ(good.exit_code, 0) << good;
  EXPECT_THAT(good.out, HasSubstr("Loaded component 1"));
}

TEST_F(RuntimeLoadTest, ContainerStopsCleanlyOnSigtermWithComponentsLoaded) {
  auto load = component({"load", "/" + container_name_, "vantage::demo::Listener", "--name",
                         unique_name("listener")});
  ASSERT_EQ(load.exit_code, 0) << load;
  container_->stop();
  EXPECT_FALSE(container_->had_to_be_killed());
  EXPECT_EQ(container_->exit_code(), 0) << container_->output();
}

TEST(ComponentTypesTest, ListsTheDemoAndTestPluginClassesWithTheirLibraries) {
  auto r = run_vantage({"component", "types"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_THAT(r.out, HasSubstr("vantage::demo::Talker  (libvantage_demo_components.so)"));
  EXPECT_THAT(
      r.out,
      HasSubstr("vantage::behaviour::ManagedTalker  (libvantage_behaviour_test_components.so)"));
}

}  // namespace
}  // namespace vantage
