/* What host/gen_data.c generates for the firmware (into target/firmware/gen/):
 * the policies it trained, the observations it recorded with the host's
 * outputs, and the host's closed-loop episodes. Nothing here is committed:
 * the data are made by every build. */
#ifndef FIRMWARE_GEN_DATA_H
#define FIRMWARE_GEN_DATA_H

#include <stddef.h>
#include <stdint.h>

/* Saved policies (the library's format): the DQN's 4-64-64-2 network when
 * its training met the criterion, and a snapshot from episode 150 of that
 * training, whose greedy episodes end at many different lengths. */
extern const uint8_t trained_policy[];
extern const size_t trained_policy_len;
extern const uint8_t early_policy[];
extern const size_t early_policy_len;

/* Observations (4 floats each, as bits) and the host's outputs for them
 * from the trained policy (2 floats each, as bits). */
#define VECTOR_COUNT 10000u
extern const uint32_t vector_obs[VECTOR_COUNT * 4u];
extern const uint32_t vector_out[VECTOR_COUNT * 2u];

/* The host's closed-loop episodes: LOOP_EPISODES episodes from one
 * generator seeded LOOP_SEED, for each policy; per episode the return (as
 * float bits) and a CRC-32 of the trajectory (every observation's bits and
 * every action). */
#define LOOP_EPISODES 20u
#define LOOP_SEED 777u
typedef struct {
    uint32_t return_bits;
    uint32_t trajectory_crc;
} episode_record;
extern const episode_record trained_episodes[LOOP_EPISODES];
extern const episode_record early_episodes[LOOP_EPISODES];

/* The trained policy as exported C source (rlc_mlp_export_c, prefix
 * exported_policy): exported_policy_predict and exported_policy_act. */
void exported_policy_predict(const float *obs, float *out);
uint32_t exported_policy_act(const float *obs);

/* Three more networks of other shapes, with the library's initial weights,
 * exported as C (prefixes shape0, shape1, shape2) so that every column
 * tile width (8, 4, 2, 1), a loop of tiles, and every count of inputs left
 * over after blocks of eight (1 to 7, and none) of the exported Arm
 * kernels run: 13-15-3-1, 20-17-9-6 and 1-7-2-5 (ReLU, leaky ReLU and
 * linear layers). Per network SHAPE_VECTORS observations (SHAPE_MAX_IN
 * floats each as bits, zero-padded) and the library's outputs on the host
 * (SHAPE_MAX_OUT each). */
#define SHAPE_COUNT 3u
#define SHAPE_VECTORS 300u
#define SHAPE_MAX_IN 20u
#define SHAPE_MAX_OUT 6u
typedef void (*exported_predict_fn)(const float *obs, float *out);
extern const exported_predict_fn shape_predict[SHAPE_COUNT];
extern const uint32_t shape_inputs[SHAPE_COUNT], shape_outputs[SHAPE_COUNT];
extern const uint32_t shape_obs[SHAPE_COUNT * SHAPE_VECTORS * SHAPE_MAX_IN];
extern const uint32_t shape_out[SHAPE_COUNT * SHAPE_VECTORS * SHAPE_MAX_OUT];

#endif
