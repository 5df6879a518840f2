# sEMG channels of the exoskeleton (amplifier order: column k of /emg/raw is channels[k]) and the
# movements they serve. A movement is triggered only when EVERY muscle of its set is above its own
# rest threshold (paper eq. 22), so a set lists the surface-recordable prime movers that are reliably
# active in that movement — adding a weak synergist would make the movement harder to trigger, not
# more certain. Deep prime movers (supraspinatus, brachialis, subscapularis, infraspinatus,
# coracobrachialis) cannot be recorded with surface electrodes and are left out.
# The paper records deltoid (anterior, middle, posterior), biceps and triceps; the other three
# channels complete the 8 of eq. 21.
channels:
  - deltoid_anterior
  - deltoid_middle
  - deltoid_posterior
  - biceps            # biceps brachii
  - triceps           # triceps brachii (lateral head)
  - pectoralis_major  # sternocostal and clavicular parts under one electrode pair
  - latissimus_dorsi
  - brachioradialis

movements:
  # Anterior deltoid is the prime flexor of the shoulder; clavicular pectoralis and biceps (long
  # head) only assist and are quiet in light flexion with the elbow supported by the robot.
  shoulder_flexion: [deltoid_anterior]
  # Posterior deltoid and latissimus dorsi extend the humerus together (teres major is deep).
  shoulder_extension: [deltoid_posterior, latissimus_dorsi]
  # Middle deltoid is the abductor recordable at the surface (supraspinatus starts it, deep).
  shoulder_abduction: [deltoid_middle]
  # Latissimus dorsi and pectoralis major both pull the humerus down to the side.
  shoulder_adduction: [latissimus_dorsi, pectoralis_major]
  # Pectoralis major with the anterior deltoid brings the arm across the chest.
  horizontal_adduction: [pectoralis_major, deltoid_anterior]
  # Posterior deltoid takes the arm back in the horizontal plane (infraspinatus, teres minor deep).
  horizontal_abduction: [deltoid_posterior]
  # Biceps and brachioradialis flex the elbow in every forearm position the handle allows
  # (brachialis, the strongest flexor, is deep).
  elbow_flexion: [biceps, brachioradialis]
  # Triceps is the elbow extensor (anconeus is small).
  elbow_extension: [triceps]
