// Constraints and indexes of the episode graph, one statement per line ending in a semicolon.
// Every node is keyed by (run, id); the indexes serve the Decision Engine's named queries.
CREATE CONSTRAINT graph_run_key IF NOT EXISTS FOR (n:Run) REQUIRE (n.run, n.id) IS UNIQUE;
CREATE CONSTRAINT graph_parameter_key IF NOT EXISTS FOR (n:Parameter) REQUIRE (n.run, n.id) IS UNIQUE;
CREATE CONSTRAINT graph_action_key IF NOT EXISTS FOR (n:Action) REQUIRE (n.run, n.id) IS UNIQUE;
CREATE CONSTRAINT graph_perception_key IF NOT EXISTS FOR (n:Perception) REQUIRE (n.run, n.id) IS UNIQUE;
CREATE CONSTRAINT graph_state_key IF NOT EXISTS FOR (n:State) REQUIRE (n.run, n.id) IS UNIQUE;
CREATE CONSTRAINT graph_reward_key IF NOT EXISTS FOR (n:Reward) REQUIRE (n.run, n.id) IS UNIQUE;
CREATE CONSTRAINT graph_projection_key IF NOT EXISTS FOR (n:Projection) REQUIRE (n.run, n.name) IS UNIQUE;
CREATE INDEX graph_perception_name IF NOT EXISTS FOR (n:Perception) ON (n.run, n.name);
CREATE INDEX graph_perception_time IF NOT EXISTS FOR (n:Perception) ON (n.run, n.t_ns);
CREATE INDEX graph_perception_action IF NOT EXISTS FOR (n:Perception) ON (n.run, n.action_id);
CREATE INDEX graph_state_time IF NOT EXISTS FOR (n:State) ON (n.run, n.t_ns);
CREATE INDEX graph_reward_time IF NOT EXISTS FOR (n:Reward) ON (n.run, n.t_ns);
CREATE INDEX graph_action_time IF NOT EXISTS FOR (n:Action) ON (n.run, n.t_ns);
CREATE INDEX graph_action_engine IF NOT EXISTS FOR (n:Action) ON (n.run, n.engine);
CREATE INDEX decision_perception_name_value IF NOT EXISTS FOR (n:Perception) ON (n.run, n.name, n.value)
