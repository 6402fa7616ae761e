/* example.c: how a module uses the exported policy@AND_LEARNER@,
 * @SOURCE@.
 * A host demo (it prints with stdio; the exported files need no library):
 *
 *     cc -std=c99 -O2 -ffp-contract=off example.c@GAPS_C@ -o example && ./example
 *
 * On the robot, the observation comes from the module's sensors and its
 * neighbours (srmr_policy.h says which bits), the random numbers from its
 * own generator, and the reward from its odometry. */

/* 1 when the learner was exported too. */
#define SRMR_EXAMPLE_LEARNER @LEARNER@

#include "srmr_policy.h"
#if SRMR_EXAMPLE_LEARNER
#include "srmr_gaps.h"
#endif
#include <stdio.h>

/* xorshift64*: a stand-in for the module's random source. */
static uint64_t state = 0x9e3779b97f4a7c15ull;

static uint64_t next_random(void)
{
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return state * 0x2545f4914f6cdd1dull;
}

#if SRMR_EXAMPLE_LEARNER
/* The learner's whole state, in RAM (static: no allocation). */
static srmr_gaps learner;
#endif

int main(void)
{
    /* Modules to the East, South-East and South: the Moore bits 2, 3, 4. */
    const uint32_t seen = srmr_moore((1u << 2) | (1u << 3) | (1u << 4));
    uint32_t o;
    int t;
    printf("observation %lu: greedy action %d\n", (unsigned long)seen, srmr_policy_greedy(seen));
    for (t = 0; t < 5; t++) {
        /* Any neighbourhood, as the sensors might report it. */
        o = srmr_moore((uint32_t)(next_random() >> 56));
        printf("observation %lu: greedy %d, sampled %d\n", (unsigned long)o, srmr_policy_greedy(o),
               srmr_policy_sample(o, (uint32_t)(next_random() >> 32)));
    }
#if SRMR_EXAMPLE_LEARNER
    {
        unsigned long long e;
        double reward, u;
        int a;
        srmr_gaps_init(&learner);
        /* Go on learning after the policy's training, at its final
         * schedules. */
        for (e = SRMR_GAPS_TRAINED_EPISODES; e < SRMR_GAPS_TRAINED_EPISODES + 3; e++) {
            srmr_gaps_begin_episode(&learner, srmr_schedule_at(&srmr_beta_schedule, e));
            reward = 0.0;
            for (t = 0; t < 50; t++) {
                o = srmr_moore((uint32_t)(next_random() >> 56));
                u = (double)(next_random() >> 11) * 0x1p-53;
                a = srmr_gaps_act(&learner, o, u);
                /* Pretend every E move went through, every W one too. */
                reward += (a == SRMR_E) - (a == SRMR_W);
            }
            srmr_gaps_end_episode(&learner, reward, srmr_schedule_at(&srmr_alpha_schedule, e));
            printf("episode %llu: reward %.0f, greedy after observation %lu now %d\n", e, reward,
                   (unsigned long)seen, srmr_gaps_greedy(&learner, seen));
        }
    }
#endif
    return 0;
}
